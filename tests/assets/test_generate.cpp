// The committed asset database (assets/ in the source tree) is exactly what the generator makes: a fresh
// run into a scratch directory produces the same set of files with the same bytes; a second run with a
// different thread count changes nothing either.
#include <chrono>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <set>
#include <string>

#include <omp.h>

#include <catch2/catch.hpp>

#include "common/test_util.h"
#include "dishload/assets/generate.h"

namespace fs = std::filesystem;

namespace {

std::set<std::string> RelativeFiles(const fs::path& root) {
  std::set<std::string> out;
  for (const auto& e : fs::recursive_directory_iterator(root)) {
    if (e.is_regular_file()) out.insert(fs::relative(e.path(), root).generic_string());
  }
  return out;
}

std::string Slurp(const fs::path& p) {
  std::ifstream f(p, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(f), std::istreambuf_iterator<char>());
}

void CheckSameTree(const fs::path& expected, const fs::path& actual) {
  const std::set<std::string> a = RelativeFiles(expected), b = RelativeFiles(actual);
  CHECK(a == b);
  for (const std::string& rel : a) {
    CAPTURE(rel);
    if (b.count(rel)) CHECK(Slurp(expected / rel) == Slurp(actual / rel));
  }
}

}  // namespace

TEST_CASE("generate: committed assets are byte-identical to a fresh run", "[assets][generate]") {
  const fs::path committed = dishload::test::SourcePath("assets");
  REQUIRE(fs::is_directory(committed));
  const fs::path out = fs::path(dishload::test::ScratchDir()) / "assets_regenerated";
  fs::remove_all(out);
  const auto t0 = std::chrono::steady_clock::now();
  const std::string summary = dishload::GenerateAssets(out.string());
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  UNSCOPED_INFO("generation took " << seconds << " s\n" << summary);
  CHECK(!summary.empty());
  CheckSameTree(committed, out);

  // Another thread count: the same bytes.
  const fs::path out1 = fs::path(dishload::test::ScratchDir()) / "assets_regenerated_1thread";
  fs::remove_all(out1);
  const int threads = omp_get_max_threads();
  omp_set_num_threads(threads > 1 ? 1 : 2);
  dishload::GenerateAssets(out1.string());
  omp_set_num_threads(threads);
  CheckSameTree(out, out1);
}
