#pragma once
/// @file
/// A small JSON value with a writer and a strict reader, enough for model files and test fixtures.
/// Numbers are doubles written with 17 significant digits, so every finite double round-trips exactly;
/// non-finite numbers are rejected on writing (JSON has none). Object keys keep insertion order.

#include <string>
#include <utility>
#include <vector>

#include <Eigen/Core>

namespace dishload::json {

class Value {
 public:
  enum class Type { kNull, kBool, kNumber, kString, kArray, kObject };

  Value() = default;
  Value(bool b) : type_(Type::kBool), bool_(b) {}  // NOLINT: implicit on purpose
  Value(double d) : type_(Type::kNumber), number_(d) {}  // NOLINT
  Value(int i) : type_(Type::kNumber), number_(i) {}  // NOLINT
  Value(const char* s) : type_(Type::kString), string_(s) {}  // NOLINT
  Value(std::string s) : type_(Type::kString), string_(std::move(s)) {}  // NOLINT
  static Value Array() { Value v; v.type_ = Type::kArray; return v; }
  static Value Object() { Value v; v.type_ = Type::kObject; return v; }
  /// An array of numbers from a vector, or (rows) an array of arrays from a matrix.
  static Value FromVector(const Eigen::VectorXd& v);
  static Value FromMatrix(const Eigen::MatrixXd& m);

  Type type() const { return type_; }
  bool is_null() const { return type_ == Type::kNull; }
  bool is_number() const { return type_ == Type::kNumber; }
  bool is_string() const { return type_ == Type::kString; }
  bool is_array() const { return type_ == Type::kArray; }
  bool is_object() const { return type_ == Type::kObject; }

  /// Typed access; each throws InvalidInput naming `what` (the key path the caller is reading) on a type
  /// mismatch.
  bool AsBool(const std::string& what = "value") const;
  double AsNumber(const std::string& what = "value") const;
  int AsInt(const std::string& what = "value") const;  ///< a number that is an integer in int range
  const std::string& AsString(const std::string& what = "value") const;
  const std::vector<Value>& AsArray(const std::string& what = "value") const;
  Eigen::VectorXd AsVector(const std::string& what = "value") const;  ///< array of numbers
  Eigen::MatrixXd AsMatrix(const std::string& what = "value") const;  ///< array of equal-length arrays

  /// Arrays: append. Objects: set (replacing an existing key) and look up.
  void Push(Value v);
  void Set(const std::string& key, Value v);
  bool Has(const std::string& key) const;
  /// The member `key`; throws InvalidInput ("missing key ...") when absent or not an object.
  const Value& At(const std::string& key) const;
  const std::vector<std::pair<std::string, Value>>& members() const { return object_; }

 private:
  Type type_ = Type::kNull;
  bool bool_ = false;
  double number_ = 0.0;
  std::string string_;
  std::vector<Value> array_;
  std::vector<std::pair<std::string, Value>> object_;
};

/// Serialises `v`; `indent` > 0 pretty-prints objects (number arrays stay on one line).
/// Throws InvalidInput on a non-finite number.
std::string Write(const Value& v, int indent = 1);

/// Parses a complete JSON text (trailing whitespace only). Throws InvalidInput with the byte offset and
/// what was expected on malformed or truncated text.
Value Parse(const std::string& text);

/// Reads and parses a file; throws FileError naming the path on I/O or parse errors.
Value ReadFile(const std::string& path);
/// Writes Write(v) to a file; throws FileError naming the path on failure.
void WriteFile(const std::string& path, const Value& v);

}  // namespace dishload::json
