#define CATCH_CONFIG_MAIN
#include <catch2/catch.hpp>

#include <filesystem>

#include "common/test_util.h"

namespace dishload::test {
std::string ScratchDir() {
  const std::filesystem::path dir = std::filesystem::path(DISHLOAD_BINARY_DIR) / "test_scratch";
  std::filesystem::create_directories(dir);
  return dir.string();
}
}  // namespace dishload::test
