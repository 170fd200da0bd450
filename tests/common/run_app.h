#pragma once
// Running the command-line apps from tests: exit code and everything they printed.
#include <sys/wait.h>

#include <cstdlib>
#include <fstream>
#include <functional>
#include <sstream>
#include <string>

#include "common/test_util.h"

namespace dishload::test {

struct AppRun {
  int exit_code;       ///< -1 if the process did not exit normally
  std::string output;  ///< stdout and stderr
};

/// Path of a built app.
inline std::string AppPath(const std::string& name) { return std::string(DISHLOAD_BINARY_DIR) + "/apps/" + name; }

/// Whole contents of a file ("" if missing).
inline std::string Slurp(const std::string& path) {
  std::ifstream f(path, std::ios::binary);
  std::stringstream ss;
  ss << f.rdbuf();
  return ss.str();
}

/// Runs a shell command with stdout and stderr captured in a scratch log named after the command and `tag`.
inline AppRun RunCommand(const std::string& command, const std::string& tag = "") {
  const std::string log = ScratchDir() + "/run_" + std::to_string(std::hash<std::string>{}(command + tag)) + ".log";
  const int status = std::system((command + " > " + log + " 2>&1").c_str());
  return {WIFEXITED(status) ? WEXITSTATUS(status) : -1, Slurp(log)};
}

/// Runs app `name` with `args`.
inline AppRun RunApp(const std::string& name, const std::string& args) {
  return RunCommand(AppPath(name) + " " + args);
}

}  // namespace dishload::test
