// Atomic writes leave the old file or the new one, never a part; numbers print to text that reads back.
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <limits>
#include <sstream>
#include <stdexcept>
#include <string>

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

TEST_CASE("file_util: a failing writer leaves the old file whole and no temporary behind", "[core][file]") {
  const std::string dir = dishload::test::ScratchDir() + "/file_util_writer";
  fs::remove_all(dir);
  fs::create_directories(dir);
  const std::string path = dir + "/out.bin";
  dishload::WriteFileAtomically(path, "old\n");
  // The writer gets a hidden temporary path in the same directory and writes half a file, then fails.
  std::string seen;
  CHECK_THROWS_AS(dishload::WriteFileAtomically(path,
                                                [&](const std::string& tmp) {
                                                  seen = tmp;
                                                  std::ofstream(tmp) << "half";
                                                  throw std::runtime_error("writer failed");
                                                }),
                  std::runtime_error);
  CHECK(fs::path(seen).parent_path() == fs::path(path).parent_path());
  CHECK(fs::path(seen).filename().string().rfind(".out.bin.tmp.", 0) == 0);
  CHECK(Slurp(path) == "old\n");
  // A writer that creates nothing is a FileError naming the target.
  try {
    dishload::WriteFileAtomically(path, [](const std::string&) {});
    FAIL("no exception");
  } catch (const dishload::FileError& e) {
    CHECK(e.path() == path);
  }
  CHECK(Slurp(path) == "old\n");
  // A writer that succeeds replaces the file.
  dishload::WriteFileAtomically(path, [](const std::string& tmp) { std::ofstream(tmp) << "new\n"; });
  CHECK(Slurp(path) == "new\n");
  int entries = 0;
  for (const auto& e : fs::directory_iterator(dir)) entries += e.path().filename() != "out.bin";
  CHECK(entries == 0);
  // Two calls never share a temporary name (threads of one process).
  std::string first, second;
  dishload::WriteFileAtomically(path, [&](const std::string& tmp) { first = tmp; std::ofstream(tmp) << "a"; });
  dishload::WriteFileAtomically(path, [&](const std::string& tmp) { second = tmp; std::ofstream(tmp) << "b"; });
  CHECK(first != second);
  // A directory in the way is a FileError, and the directory survives.
  const std::string sub = dir + "/sub";
  fs::create_directories(sub);
  CHECK_THROWS_AS(dishload::WriteFileAtomically(sub, "x"), dishload::FileError);
  CHECK(fs::is_directory(sub));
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
