#pragma once
// A small command-line parser shared by the apps: typed --flags with defaults and help text, --help, and a
// main() wrapper that turns errors into a message and an exit code (1: the work failed, 2: bad usage).
#include <functional>
#include <map>
#include <stdexcept>
#include <string>
#include <vector>

namespace dishload::cli {

/// Bad usage: an unknown flag, a missing or malformed value.
class UsageError : public std::runtime_error {
 public:
  explicit UsageError(const std::string& what) : std::runtime_error(what) {}
};

class CommandLine {
 public:
  CommandLine(std::string program, std::string summary);
  void AddString(const std::string& name, const std::string& default_value, const std::string& help);
  void AddInt(const std::string& name, long long default_value, const std::string& help);
  void AddDouble(const std::string& name, double default_value, const std::string& help);
  void AddFlag(const std::string& name, const std::string& help);
  /// Parses argv; returns false when --help was asked for (the help is printed). Throws UsageError.
  bool Parse(int argc, char** argv);
  std::string GetString(const std::string& name) const;
  long long GetInt(const std::string& name) const;
  double GetDouble(const std::string& name) const;
  bool GetFlag(const std::string& name) const;
  /// Whether the user gave the flag (rather than its default applying).
  bool Given(const std::string& name) const;
  std::string Help() const;

 private:
  enum class Kind { kString, kInt, kDouble, kFlag };
  struct Option {
    Kind kind;
    std::string value;
    std::string help;
    bool given{false};
  };
  const Option& Find(const std::string& name, Kind kind) const;
  std::string program_, summary_;
  std::map<std::string, Option> options_;
  std::vector<std::string> order_;
};

/// Parses a comma- or space-separated list of finite numbers given to --flag. `want` > 0 demands exactly
/// that many; 0 demands at least one. Throws UsageError naming the flag and the text.
std::vector<double> ParseNumberList(const std::string& flag, const std::string& text, std::size_t want = 0);

/// Runs `body`, printing "program: message" on error. dishload::Error and std::exception exit 1, UsageError
/// exits 2 (with a hint to --help).
int Run(const std::string& program, const std::function<int()>& body);

}  // namespace dishload::cli
