// A small strict JSON reader and writer (RFC 8259 subset: no \u escapes beyond the basic plane's ASCII
// range are decoded into UTF-8 faithfully; that is all model files need).
#include "dishload/learn/json.h"

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <limits>
#include <sstream>

#include "dishload/core/error.h"

namespace dishload::json {

namespace {
const char* TypeName(Value::Type t) {
  switch (t) {
    case Value::Type::kNull: return "null";
    case Value::Type::kBool: return "bool";
    case Value::Type::kNumber: return "number";
    case Value::Type::kString: return "string";
    case Value::Type::kArray: return "array";
    case Value::Type::kObject: return "object";
  }
  return "?";
}
}  // namespace

Value Value::FromVector(const Eigen::VectorXd& v) {
  Value a = Array();
  a.array_.reserve(v.size());
  for (Eigen::Index i = 0; i < v.size(); ++i) a.array_.emplace_back(v[i]);
  return a;
}

Value Value::FromMatrix(const Eigen::MatrixXd& m) {
  Value a = Array();
  for (Eigen::Index r = 0; r < m.rows(); ++r) a.array_.push_back(FromVector(m.row(r).transpose()));
  return a;
}

bool Value::AsBool(const std::string& what) const {
  DISHLOAD_THROW_UNLESS(type_ == Type::kBool, what << " must be a bool, got " << TypeName(type_));
  return bool_;
}
double Value::AsNumber(const std::string& what) const {
  DISHLOAD_THROW_UNLESS(type_ == Type::kNumber, what << " must be a number, got " << TypeName(type_));
  return number_;
}
int Value::AsInt(const std::string& what) const {
  const double d = AsNumber(what);
  DISHLOAD_THROW_UNLESS(d == std::floor(d) && std::abs(d) <= std::numeric_limits<int>::max(),
                        what << " must be an integer, got " << d);
  return static_cast<int>(d);
}
const std::string& Value::AsString(const std::string& what) const {
  DISHLOAD_THROW_UNLESS(type_ == Type::kString, what << " must be a string, got " << TypeName(type_));
  return string_;
}
const std::vector<Value>& Value::AsArray(const std::string& what) const {
  DISHLOAD_THROW_UNLESS(type_ == Type::kArray, what << " must be an array, got " << TypeName(type_));
  return array_;
}
Eigen::VectorXd Value::AsVector(const std::string& what) const {
  const auto& a = AsArray(what);
  Eigen::VectorXd v(a.size());
  for (std::size_t i = 0; i < a.size(); ++i) v[i] = a[i].AsNumber(what + "[" + std::to_string(i) + "]");
  return v;
}
Eigen::MatrixXd Value::AsMatrix(const std::string& what) const {
  const auto& a = AsArray(what);
  if (a.empty()) return Eigen::MatrixXd(0, 0);
  const Eigen::VectorXd first = a[0].AsVector(what + "[0]");
  Eigen::MatrixXd m(a.size(), first.size());
  for (std::size_t r = 0; r < a.size(); ++r) {
    const Eigen::VectorXd row = r == 0 ? first : a[r].AsVector(what + "[" + std::to_string(r) + "]");
    DISHLOAD_THROW_UNLESS(row.size() == first.size(), what << "[" << r << "] has " << row.size()
                                                           << " entries, row 0 has " << first.size());
    m.row(r) = row.transpose();
  }
  return m;
}

void Value::Push(Value v) {
  DISHLOAD_THROW_UNLESS(type_ == Type::kArray, "Push on a JSON " << TypeName(type_));
  array_.push_back(std::move(v));
}
void Value::Set(const std::string& key, Value v) {
  DISHLOAD_THROW_UNLESS(type_ == Type::kObject, "Set on a JSON " << TypeName(type_));
  for (auto& kv : object_)
    if (kv.first == key) {
      kv.second = std::move(v);
      return;
    }
  object_.emplace_back(key, std::move(v));
}
bool Value::Has(const std::string& key) const {
  if (type_ != Type::kObject) return false;
  for (const auto& kv : object_)
    if (kv.first == key) return true;
  return false;
}
const Value& Value::At(const std::string& key) const {
  DISHLOAD_THROW_UNLESS(type_ == Type::kObject, "looking up key '" << key << "' in a JSON " << TypeName(type_));
  for (const auto& kv : object_)
    if (kv.first == key) return kv.second;
  DISHLOAD_THROW_UNLESS(false, "missing key '" << key << "'");
  return *this;  // unreachable
}

// ---------------------------------------------------------------------------------------------------------
// Writer

namespace {
void WriteString(const std::string& s, std::string* out) {
  out->push_back('"');
  for (unsigned char c : s) {
    switch (c) {
      case '"': *out += "\\\""; break;
      case '\\': *out += "\\\\"; break;
      case '\n': *out += "\\n"; break;
      case '\t': *out += "\\t"; break;
      case '\r': *out += "\\r"; break;
      default:
        if (c < 0x20) {
          char buf[8];
          std::snprintf(buf, sizeof buf, "\\u%04x", c);
          *out += buf;
        } else {
          out->push_back(static_cast<char>(c));
        }
    }
  }
  out->push_back('"');
}

void WriteNumber(double d, std::string* out) {
  DISHLOAD_THROW_UNLESS(std::isfinite(d), "JSON cannot hold the non-finite number " << d);
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.17g", d);
  *out += buf;
}

bool IsFlat(const std::vector<Value>& a) {
  for (const Value& v : a)
    if (v.is_array() || v.is_object()) return false;
  return true;
}

void WriteValue(const Value& v, int indent, int depth, std::string* out) {
  const auto newline = [&](int d) {
    if (indent <= 0) return;
    out->push_back('\n');
    out->append(static_cast<std::size_t>(indent * d), ' ');
  };
  switch (v.type()) {
    case Value::Type::kNull: *out += "null"; break;
    case Value::Type::kBool: *out += v.AsBool() ? "true" : "false"; break;
    case Value::Type::kNumber: WriteNumber(v.AsNumber(), out); break;
    case Value::Type::kString: WriteString(v.AsString(), out); break;
    case Value::Type::kArray: {
      const auto& a = v.AsArray();
      const bool flat = IsFlat(a);
      out->push_back('[');
      for (std::size_t i = 0; i < a.size(); ++i) {
        if (i) out->push_back(',');
        if (!flat) newline(depth + 1);
        WriteValue(a[i], indent, depth + 1, out);
      }
      if (!flat && !a.empty()) newline(depth);
      out->push_back(']');
      break;
    }
    case Value::Type::kObject: {
      out->push_back('{');
      const auto& m = v.members();
      for (std::size_t i = 0; i < m.size(); ++i) {
        if (i) out->push_back(',');
        newline(depth + 1);
        WriteString(m[i].first, out);
        *out += indent > 0 ? ": " : ":";
        WriteValue(m[i].second, indent, depth + 1, out);
      }
      if (!m.empty()) newline(depth);
      out->push_back('}');
      break;
    }
  }
}
}  // namespace

std::string Write(const Value& v, int indent) {
  std::string out;
  WriteValue(v, indent, 0, &out);
  out.push_back('\n');
  return out;
}

// ---------------------------------------------------------------------------------------------------------
// Reader

namespace {
class Parser {
 public:
  explicit Parser(const std::string& text) : s_(text) {}

  Value ParseDocument() {
    Value v = ParseValue(0);
    SkipSpace();
    if (pos_ != s_.size()) Fail("end of text");
    return v;
  }

 private:
  [[noreturn]] void Fail(const std::string& expected) const {
    std::ostringstream os;
    os << "JSON parse error at byte " << pos_ << ": expected " << expected;
    if (pos_ >= s_.size()) os << ", reached the end of the text (truncated?)";
    else os << ", found '" << s_[pos_] << "'";
    throw InvalidInput(os.str());
  }
  void SkipSpace() {
    while (pos_ < s_.size() && (s_[pos_] == ' ' || s_[pos_] == '\n' || s_[pos_] == '\t' || s_[pos_] == '\r')) ++pos_;
  }
  bool Eat(char c) {
    SkipSpace();
    if (pos_ < s_.size() && s_[pos_] == c) {
      ++pos_;
      return true;
    }
    return false;
  }
  void Expect(char c) {
    if (!Eat(c)) Fail(std::string("'") + c + "'");
  }
  void ExpectWord(const char* w) {
    for (const char* p = w; *p; ++p, ++pos_)
      if (pos_ >= s_.size() || s_[pos_] != *p) Fail(std::string("'") + w + "'");
  }

  Value ParseValue(int depth) {
    if (depth > 200) Fail("less nesting");
    SkipSpace();
    if (pos_ >= s_.size()) Fail("a value");
    const char c = s_[pos_];
    if (c == '{') return ParseObject(depth);
    if (c == '[') return ParseArray(depth);
    if (c == '"') return Value(ParseString());
    if (c == 't') { ExpectWord("true"); return Value(true); }
    if (c == 'f') { ExpectWord("false"); return Value(false); }
    if (c == 'n') { ExpectWord("null"); return Value(); }
    if (c == '-' || (c >= '0' && c <= '9')) return Value(ParseNumber());
    Fail("a value");
  }

  Value ParseObject(int depth) {
    Expect('{');
    Value obj = Value::Object();
    if (Eat('}')) return obj;
    do {
      SkipSpace();
      if (pos_ >= s_.size() || s_[pos_] != '"') Fail("a string key");
      const std::string key = ParseString();
      Expect(':');
      obj.Set(key, ParseValue(depth + 1));
    } while (Eat(','));
    Expect('}');
    return obj;
  }

  Value ParseArray(int depth) {
    Expect('[');
    Value arr = Value::Array();
    if (Eat(']')) return arr;
    do {
      arr.Push(ParseValue(depth + 1));
    } while (Eat(','));
    Expect(']');
    return arr;
  }

  std::string ParseString() {
    ++pos_;  // opening quote
    std::string out;
    while (true) {
      if (pos_ >= s_.size()) Fail("a closing '\"'");
      const char c = s_[pos_++];
      if (c == '"') return out;
      if (static_cast<unsigned char>(c) < 0x20) {
        --pos_;
        Fail("no control character in a string");
      }
      if (c != '\\') {
        out.push_back(c);
        continue;
      }
      if (pos_ >= s_.size()) Fail("an escape");
      const char e = s_[pos_++];
      switch (e) {
        case '"': out.push_back('"'); break;
        case '\\': out.push_back('\\'); break;
        case '/': out.push_back('/'); break;
        case 'b': out.push_back('\b'); break;
        case 'f': out.push_back('\f'); break;
        case 'n': out.push_back('\n'); break;
        case 'r': out.push_back('\r'); break;
        case 't': out.push_back('\t'); break;
        case 'u': {
          if (pos_ + 4 > s_.size()) Fail("four hex digits");
          const std::string hex = s_.substr(pos_, 4);
          char* end = nullptr;
          const long code = std::strtol(hex.c_str(), &end, 16);
          if (end != hex.c_str() + 4) Fail("four hex digits");
          pos_ += 4;
          if (code < 0x80) {
            out.push_back(static_cast<char>(code));
          } else if (code < 0x800) {
            out.push_back(static_cast<char>(0xC0 | (code >> 6)));
            out.push_back(static_cast<char>(0x80 | (code & 0x3F)));
          } else {
            out.push_back(static_cast<char>(0xE0 | (code >> 12)));
            out.push_back(static_cast<char>(0x80 | ((code >> 6) & 0x3F)));
            out.push_back(static_cast<char>(0x80 | (code & 0x3F)));
          }
          break;
        }
        default: --pos_; Fail("a valid escape");
      }
    }
  }

  double ParseNumber() {
    const std::size_t start = pos_;
    if (s_[pos_] == '-') ++pos_;
    auto digits = [&] {
      const std::size_t d0 = pos_;
      while (pos_ < s_.size() && s_[pos_] >= '0' && s_[pos_] <= '9') ++pos_;
      return pos_ > d0;
    };
    const std::size_t int_start = pos_;
    if (!digits()) Fail("a digit");
    if (s_[int_start] == '0' && pos_ - int_start > 1) {
      pos_ = int_start;
      Fail("no leading zero");
    }
    if (pos_ < s_.size() && s_[pos_] == '.') {
      ++pos_;
      if (!digits()) Fail("a digit after '.'");
    }
    if (pos_ < s_.size() && (s_[pos_] == 'e' || s_[pos_] == 'E')) {
      ++pos_;
      if (pos_ < s_.size() && (s_[pos_] == '+' || s_[pos_] == '-')) ++pos_;
      if (!digits()) Fail("an exponent");
    }
    const std::string token = s_.substr(start, pos_ - start);
    const double d = std::strtod(token.c_str(), nullptr);
    if (!std::isfinite(d)) {
      pos_ = start;
      Fail("a finite number");
    }
    return d;
  }

  const std::string& s_;
  std::size_t pos_ = 0;
};
}  // namespace

Value Parse(const std::string& text) { return Parser(text).ParseDocument(); }

Value ReadFile(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw FileError(path, "cannot open for reading");
  std::ostringstream ss;
  ss << in.rdbuf();
  try {
    return Parse(ss.str());
  } catch (const InvalidInput& e) {
    throw FileError(path, e.what());
  }
}

void WriteFile(const std::string& path, const Value& v) {
  std::string text;
  try {
    text = Write(v);
  } catch (const InvalidInput& e) {
    throw FileError(path, e.what());
  }
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  if (!out) throw FileError(path, "cannot open for writing");
  out << text;
  out.flush();
  if (!out) throw FileError(path, "write failed");
}

}  // namespace dishload::json
