#pragma once
/// @file
/// Exception types thrown by dishload, and the checking macro used for user-facing input.
///
/// Two tiers (after drake): DISHLOAD_THROW_UNLESS for anything a caller can get wrong (files, arguments,
/// data); it is always on and its message prints the offending values. Internal invariants use assert().

#include <sstream>
#include <stdexcept>
#include <string>

namespace dishload {

/// Base of every exception dishload throws.
class Error : public std::runtime_error {
 public:
  explicit Error(const std::string& what) : std::runtime_error(what) {}
};

/// A file could not be opened, read, parsed or written. what() starts with the path.
class FileError : public Error {
 public:
  FileError(std::string path, const std::string& problem)
      : Error(path + ": " + problem), path_(std::move(path)) {}
  /// The file the problem is about.
  const std::string& path() const { return path_; }

 private:
  std::string path_;
};

/// An argument or a piece of data is unusable: NaN, empty, degenerate, out of range.
class InvalidInput : public Error {
 public:
  explicit InvalidInput(const std::string& what) : Error(what) {}
};

namespace internal {
[[noreturn]] inline void ThrowInvalid(const char* cond, const char* file, int line, const std::string& msg) {
  std::ostringstream os;
  os << msg << " [failed: " << cond << " at " << file << ":" << line << "]";
  throw InvalidInput(os.str());
}
}  // namespace internal

}  // namespace dishload

/// Throws dishload::InvalidInput unless `cond` holds. `msg` is a stream expression, for example
/// `DISHLOAD_THROW_UNLESS(h > 0, "time step must be positive, got h = " << h);`
#define DISHLOAD_THROW_UNLESS(cond, msg)                                                   \
  do {                                                                                     \
    if (!(cond)) {                                                                         \
      std::ostringstream dishload_os_;                                                     \
      dishload_os_ << msg;                                                                 \
      ::dishload::internal::ThrowInvalid(#cond, __FILE__, __LINE__, dishload_os_.str());   \
    }                                                                                      \
  } while (0)
