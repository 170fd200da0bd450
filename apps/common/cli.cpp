#include "common/cli.h"

#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <iostream>
#include <sstream>

namespace dishload::cli {

CommandLine::CommandLine(std::string program, std::string summary)
    : program_(std::move(program)), summary_(std::move(summary)) {}

void CommandLine::AddString(const std::string& name, const std::string& default_value, const std::string& help) {
  options_[name] = {Kind::kString, default_value, help};
  order_.push_back(name);
}
void CommandLine::AddInt(const std::string& name, long long default_value, const std::string& help) {
  options_[name] = {Kind::kInt, std::to_string(default_value), help};
  order_.push_back(name);
}
void CommandLine::AddDouble(const std::string& name, double default_value, const std::string& help) {
  std::ostringstream os;
  os << default_value;
  options_[name] = {Kind::kDouble, os.str(), help};
  order_.push_back(name);
}
void CommandLine::AddFlag(const std::string& name, const std::string& help) {
  options_[name] = {Kind::kFlag, "0", help};
  order_.push_back(name);
}

namespace {
long long ParseInt(const std::string& flag, const std::string& text) {
  errno = 0;
  char* end = nullptr;
  const long long v = std::strtoll(text.c_str(), &end, 10);
  if (text.empty() || *end != '\0' || errno == ERANGE) throw UsageError("--" + flag + " needs an integer, got '" + text + "'");
  return v;
}
double ParseDouble(const std::string& flag, const std::string& text) {
  errno = 0;
  char* end = nullptr;
  const double v = std::strtod(text.c_str(), &end);
  if (text.empty() || *end != '\0' || errno == ERANGE || !std::isfinite(v)) {
    throw UsageError("--" + flag + " needs a finite number, got '" + text + "'");
  }
  return v;
}
}  // namespace

bool CommandLine::Parse(int argc, char** argv) {
  for (int i = 1; i < argc; ++i) {
    std::string arg = argv[i];
    if (arg == "--help" || arg == "-h") {
      std::cout << Help();
      return false;
    }
    if (arg.rfind("--", 0) != 0) throw UsageError("unexpected argument '" + arg + "'");
    std::string name = arg.substr(2), value;
    const auto eq = name.find('=');
    bool has_value = false;
    if (eq != std::string::npos) {
      value = name.substr(eq + 1);
      name = name.substr(0, eq);
      has_value = true;
    }
    auto it = options_.find(name);
    if (it == options_.end()) throw UsageError("unknown flag --" + name);
    Option& o = it->second;
    if (o.kind == Kind::kFlag) {
      if (has_value) throw UsageError("--" + name + " takes no value");
      o.value = "1";
    } else {
      if (!has_value) {
        if (i + 1 >= argc) throw UsageError("--" + name + " needs a value");
        value = argv[++i];
      }
      if (o.kind == Kind::kInt) ParseInt(name, value);
      if (o.kind == Kind::kDouble) ParseDouble(name, value);
      o.value = value;
    }
    o.given = true;
  }
  return true;
}

const CommandLine::Option& CommandLine::Find(const std::string& name, Kind kind) const {
  auto it = options_.find(name);
  if (it == options_.end() || it->second.kind != kind) throw std::logic_error("no option --" + name + " of that type");
  return it->second;
}
std::string CommandLine::GetString(const std::string& name) const { return Find(name, Kind::kString).value; }
long long CommandLine::GetInt(const std::string& name) const { return ParseInt(name, Find(name, Kind::kInt).value); }
double CommandLine::GetDouble(const std::string& name) const {
  return ParseDouble(name, Find(name, Kind::kDouble).value);
}
bool CommandLine::GetFlag(const std::string& name) const { return Find(name, Kind::kFlag).value == "1"; }
bool CommandLine::Given(const std::string& name) const {
  auto it = options_.find(name);
  return it != options_.end() && it->second.given;
}

std::string CommandLine::Help() const {
  std::ostringstream os;
  os << "usage: " << program_ << " [flags]\n" << summary_ << "\n\nflags:\n";
  for (const std::string& name : order_) {
    const Option& o = options_.at(name);
    std::string left = "  --" + name;
    if (o.kind == Kind::kString) left += " TEXT";
    if (o.kind == Kind::kInt) left += " N";
    if (o.kind == Kind::kDouble) left += " X";
    os << left << std::string(left.size() < 26 ? 26 - left.size() : 1, ' ') << o.help;
    if (o.kind != Kind::kFlag) os << " (default: " << (o.value.empty() ? "none" : o.value) << ")";
    os << "\n";
  }
  os << "  --help                  print this and exit\n";
  return os.str();
}

std::vector<double> ParseNumberList(const std::string& flag, const std::string& text, std::size_t want) {
  std::vector<double> v;
  std::string t = text, item;
  for (char& c : t) {
    if (c == ',') c = ' ';
  }
  std::istringstream is(t);
  while (is >> item) v.push_back(ParseDouble(flag, item));
  if (v.empty() || (want > 0 && v.size() != want)) {
    throw UsageError("--" + flag + " needs " + (want ? std::to_string(want) : std::string("at least one")) +
                     " numbers, got '" + text + "'");
  }
  return v;
}

int Run(const std::string& program, const std::function<int()>& body) {
  try {
    return body();
  } catch (const UsageError& e) {
    std::cerr << program << ": " << e.what() << " (see --help)\n";
    return 2;
  } catch (const std::exception& e) {
    std::cerr << program << ": " << e.what() << "\n";
    return 1;
  }
}

}  // namespace dishload::cli
