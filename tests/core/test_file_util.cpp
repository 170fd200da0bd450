// Atomic writes leave the old file or the new one, never a part; numbers print to text that reads back.
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <limits>
#include <sstream>

#include <catch2/catch.hpp>

#include "common/test_util.h"
#include "dishload/core/error.h"
#include "dishload/core/file_util.h"
#include "dishload/core/random.h"

namespace fs = std::filesystem;

namespace {
std::string Slurp(const std::string& path) {
  std::ifstream f(path, std::ios::binary);
  std::stringstream ss;
  ss << f.rdbuf();
  return ss.str();
}
}  // namespace

TEST_CASE("file_util: atomic writes replace the file whole and leave no temporary behind", "[core][file]") {
  const std::string dir = dishload::test::ScratchDir() + "/file_util";
  fs::create_directories(dir);
  const std::string path = dir + "/out.txt";
  dishload::WriteFileAtomically(path, "first\n");
  CHECK(Slurp(path) == "first\n");
  dishload::WriteFileAtomically(path, std::string(100000, 'x'));
  CHECK(Slurp(path) == std::string(100000, 'x'));
  int entries = 0;
  for (const auto& e : fs::directory_iterator(dir)) entries += e.path().filename() != "out.txt";
  CHECK(entries == 0);
}

TEST_CASE("file_util: a write into a missing directory throws FileError naming the path", "[core][file]") {
  const std::string path = dishload::test::ScratchDir() + "/no/such/dir/out.txt";
  try {
    dishload::WriteFileAtomically(path, "x");
    FAIL("no exception");
  } catch (const dishload::FileError& e) {
    CHECK(e.path() == path);
  }
}

TEST_CASE("file_util: FormatRoundTrip reads back exactly", "[core][file]") {
  dishload::Pcg32 rng(dishload::test::TestSeed());
  const int n = dishload::test::TestCount(20000);
  int bad = 0;
  for (int i = 0; i < n; ++i) {
    const double v = std::ldexp(rng.Uniform(-1.0, 1.0), static_cast<int>(rng.Below(200)) - 100);
    bad += std::strtod(dishload::FormatRoundTrip(v).c_str(), nullptr) != v;
  }
  CHECK(bad == 0);
  CHECK(dishload::FormatRoundTrip(0.1) == "0.1");
  CHECK(dishload::FormatRoundTrip(2400) == "2400");
}
