// Cloud I/O: round trips in every format with and without normals, hand-written files in the forms other
// tools produce, and every kind of bad input, which must throw FileError naming the file.
//
// Precision: XYZ is written with the shortest round-trip decimal form, so it is exact in double. PCD and PLY
// store float32 (what PCL and every viewer use): a coordinate comes back as static_cast<float>(x) exactly,
// i.e. within 2^-24 relative (60 nm at 1 m). Normals are renormalised on load, so they match within 1e-7.
#include <cmath>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include <catch2/catch.hpp>
#include <pcl/io/pcd_io.h>
#include <pcl/point_types.h>

#include "common/test_util.h"
#include "dishload/core/error.h"
#include "dishload/core/log.h"
#include "dishload/core/random.h"
#include "dishload/geometry/cloud_io.h"

using dishload::CloudLoadOptions;
using dishload::FileError;
using dishload::NonFinitePolicy;
using dishload::PointCloud;

namespace fs = std::filesystem;

namespace {

std::string Scratch(const std::string& name) {
  const fs::path dir = fs::path(dishload::test::ScratchDir()) / "cloud_io";
  fs::create_directories(dir);
  return (dir / name).string();
}

void WriteText(const std::string& path, const std::string& text) {
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out << text;
}

PointCloud RandomCloud(int n, bool normals, std::uint64_t seed) {
  dishload::Pcg32 rng(seed);
  PointCloud c;
  for (int i = 0; i < n; ++i) {
    c.points.push_back(rng.UniformInBox({-2, -2, -2}, {2, 2, 2}));
    if (normals) c.normals.push_back(rng.UnitVector());
  }
  return c;
}

// Collects warnings for the lifetime of the object.
struct WarningCatcher {
  std::vector<std::string> messages;
  dishload::WarningSink previous;
  WarningCatcher() {
    previous = dishload::SetWarningSink([this](const std::string& m) { messages.push_back(m); });
  }
  ~WarningCatcher() { dishload::SetWarningSink(previous); }
};

double Float(double x) { return static_cast<double>(static_cast<float>(x)); }

}  // namespace

TEST_CASE("cloud_io: round trips in every format", "[geometry][cloud_io]") {
  WarningCatcher warnings;  // a clean round trip warns about nothing
  for (bool normals : {false, true}) {
    const PointCloud cloud = RandomCloud(1000, normals, dishload::test::TestSeed() + (normals ? 1 : 0));
    for (const char* ext : {".xyz", ".pcd", ".ply"}) {
      const std::string path = Scratch(std::string("round_trip") + (normals ? "_n" : "") + ext);
      CAPTURE(path);
      dishload::SavePointCloud(path, cloud);
      const PointCloud back = dishload::LoadPointCloud(path);
      REQUIRE(back.size() == cloud.size());
      REQUIRE(back.has_normals() == normals);
      const bool exact = std::string(ext) == ".xyz";
      int bad_points = 0, bad_normals = 0;
      for (int i = 0; i < cloud.size(); ++i) {
        for (int k = 0; k < 3; ++k) {
          const double expect = exact ? cloud.points[i][k] : Float(cloud.points[i][k]);
          bad_points += back.points[i][k] != expect;  // bitwise: no decimal or float rounding on top
        }
        if (normals) {
          if (exact) {
            bad_normals += (back.normals[i] - cloud.normals[i]).norm() > 1e-15;
          } else {
            bad_normals += (back.normals[i] - cloud.normals[i]).norm() > 2e-7;
          }
          bad_normals += std::abs(back.normals[i].norm() - 1.0) > 1e-15;
        }
      }
      CHECK(bad_points == 0);
      CHECK(bad_normals == 0);
    }
  }
  CHECK(warnings.messages.empty());
}

TEST_CASE("cloud_io: empty clouds round-trip when allowed", "[geometry][cloud_io]") {
  CloudLoadOptions allow;
  allow.allow_empty = true;
  for (const char* ext : {".xyz", ".pcd", ".ply"}) {
    const std::string path = Scratch(std::string("empty_cloud") + ext);
    CAPTURE(path);
    dishload::SavePointCloud(path, PointCloud{});
    CHECK(dishload::LoadPointCloud(path, allow).empty());
    CHECK_THROWS_WITH(dishload::LoadPointCloud(path), Catch::StartsWith(path) && Catch::Contains("no points"));
  }
}

TEST_CASE("cloud_io: binary_compressed PCD written by PCL", "[geometry][cloud_io]") {
  pcl::PointCloud<pcl::PointNormal> pc;
  dishload::Pcg32 rng(dishload::test::TestSeed() + 7);
  for (int i = 0; i < 300; ++i) {
    pcl::PointNormal p;
    const Eigen::Vector3d x = rng.UniformInBox({-1, -1, -1}, {1, 1, 1}), n = rng.UnitVector();
    p.x = static_cast<float>(x.x());
    p.y = static_cast<float>(x.y());
    p.z = static_cast<float>(x.z());
    p.normal_x = static_cast<float>(n.x());
    p.normal_y = static_cast<float>(n.y());
    p.normal_z = static_cast<float>(n.z());
    p.curvature = 0.0f;
    pc.push_back(p);
  }
  const std::string path = Scratch("compressed.pcd");
  REQUIRE(pcl::io::savePCDFileBinaryCompressed(path, pc) == 0);
  const PointCloud c = dishload::LoadPointCloud(path);
  REQUIRE(c.size() == 300);
  REQUIRE(c.has_normals());
  int bad = 0;
  for (int i = 0; i < 300; ++i) {
    bad += c.points[i] != Eigen::Vector3d(pc[i].x, pc[i].y, pc[i].z);
    bad += (c.normals[i] - Eigen::Vector3d(pc[i].normal_x, pc[i].normal_y, pc[i].normal_z)).norm() > 1e-6;
  }
  CHECK(bad == 0);
  fs::resize_file(path, fs::file_size(path) / 2);
  CHECK_THROWS_WITH(dishload::LoadPointCloud(path), Catch::StartsWith(path));
}

TEST_CASE("cloud_io: saving is atomic and replaces the old file", "[geometry][cloud_io]") {
  for (const char* ext : {".xyz", ".pcd", ".ply"}) {
    const std::string path = Scratch(std::string("atomic") + ext);
    dishload::SavePointCloud(path, RandomCloud(50, false, 3));
    dishload::SavePointCloud(path, RandomCloud(7, true, 4));
    CHECK(dishload::LoadPointCloud(path).size() == 7);
  }
  int leftovers = 0;
  for (const auto& entry : fs::directory_iterator(fs::path(Scratch("x")).parent_path())) {
    leftovers += entry.path().filename().string().find(".tmp.") != std::string::npos;
  }
  CHECK(leftovers == 0);
  const std::string nodir = Scratch("no_such_dir/cloud.pcd");
  CHECK_THROWS_AS(dishload::SavePointCloud(nodir, RandomCloud(3, false, 5)), FileError);
  CHECK_THROWS_WITH(dishload::SavePointCloud(Scratch("cloud.obj"), RandomCloud(3, false, 5)), Catch::Contains("cloud.obj"));
  PointCloud mismatched = RandomCloud(3, true, 6);
  mismatched.normals.pop_back();
  CHECK_THROWS_AS(dishload::SavePointCloud(Scratch("mismatch.xyz"), mismatched), FileError);
}

TEST_CASE("cloud_io: files written by hand or by other tools", "[geometry][cloud_io]") {
  SECTION("ASCII PCD with normals and an extra field") {
    const std::string path = Scratch("hand.pcd");
    WriteText(path,
              "# .PCD v0.7 - Point Cloud Data file format\nVERSION 0.7\n"
              "FIELDS x y z normal_x normal_y normal_z curvature\nSIZE 4 4 4 4 4 4 4\nTYPE F F F F F F F\n"
              "COUNT 1 1 1 1 1 1 1\nWIDTH 2\nHEIGHT 1\nVIEWPOINT 0 0 0 1 0 0 0\nPOINTS 2\nDATA ascii\n"
              "0.5 1 -2 0 0 1 0.1\n3 4 5 0 1 0 0\n");
    const PointCloud c = dishload::LoadPointCloud(path);
    REQUIRE(c.size() == 2);
    REQUIRE(c.has_normals());
    CHECK(c.points[0] == Eigen::Vector3d(0.5, 1, -2));
    CHECK(c.normals[1] == Eigen::Vector3d(0, 1, 0));
  }
  SECTION("ASCII PCD with double fields, no normals") {
    const std::string path = Scratch("double.pcd");
    WriteText(path,
              "VERSION 0.7\nFIELDS x y z\nSIZE 8 8 8\nTYPE F F F\nCOUNT 1 1 1\nWIDTH 1\nHEIGHT 1\n"
              "VIEWPOINT 0 0 0 1 0 0 0\nPOINTS 1\nDATA ascii\n0.1 0.2 0.3\n");
    const PointCloud c = dishload::LoadPointCloud(path);
    REQUIRE(c.size() == 1);
    CHECK_FALSE(c.has_normals());
    CHECK(c.points[0].isApprox(Eigen::Vector3d(0.1, 0.2, 0.3), 1e-12));
  }
  SECTION("ASCII PLY with nx ny nz (MeshLab / Open3D naming)") {
    const std::string path = Scratch("hand.ply");
    WriteText(path,
              "ply\nformat ascii 1.0\ncomment by hand\nelement vertex 3\nproperty float x\nproperty float y\n"
              "property float z\nproperty float nx\nproperty float ny\nproperty float nz\nend_header\n"
              "0 0 0 0 0 1\n1 0 0 0 0 1\n0 1 0 0 0 2\n");
    const PointCloud c = dishload::LoadPointCloud(path);
    REQUIRE(c.size() == 3);
    REQUIRE(c.has_normals());
    CHECK(c.points[1] == Eigen::Vector3d(1, 0, 0));
    CHECK(c.normals[2] == Eigen::Vector3d(0, 0, 1));  // renormalised
  }
  SECTION("ASCII PLY mesh: double coordinates, colours, faces (vertices are the cloud)") {
    const std::string path = Scratch("mesh.ply");
    WriteText(path,
              "ply\nformat ascii 1.0\nelement vertex 3\nproperty double x\nproperty double y\n"
              "property double z\nproperty uchar red\nproperty uchar green\nproperty uchar blue\n"
              "element face 1\nproperty list uchar int vertex_indices\nend_header\n"
              "0.1 0.2 0.3 255 0 0\n1 0 0 0 255 0\n0 1 0 0 0 255\n3 0 1 2\n");
    const PointCloud c = dishload::LoadPointCloud(path);
    REQUIRE(c.size() == 3);
    CHECK_FALSE(c.has_normals());
    CHECK(c.points[0] == Eigen::Vector3d(0.1, 0.2, 0.3));
  }
  SECTION("XYZ with comments, blank lines, commas and CRLF") {
    const std::string path = Scratch("hand.xyz");
    WriteText(path, "# x y z\n\n1 2 3\r\n4,5,6 # trailing comment\n  -7e-3\t+8 9.5\n");
    const PointCloud c = dishload::LoadPointCloud(path);
    REQUIRE(c.size() == 3);
    CHECK(c.points[2] == Eigen::Vector3d(-7e-3, 8, 9.5));
  }
}

TEST_CASE("cloud_io: bad files throw FileError naming the file", "[geometry][cloud_io]") {
  auto expect_error = [](const std::string& path, const std::string& what) {
    CAPTURE(path, what);
    try {
      dishload::LoadPointCloud(path);
      FAIL("no exception");
    } catch (const FileError& e) {
      CHECK(e.path() == path);
      CHECK_THAT(e.what(), Catch::StartsWith(path) && Catch::Contains(what));
    }
  };
  WarningCatcher warnings;
  for (const char* ext : {".pcd", ".ply", ".xyz"}) {
    expect_error(Scratch(std::string("missing") + ext), "no such file");
    const std::string empty = Scratch(std::string("empty") + ext);
    WriteText(empty, "");
    expect_error(empty, "empty");
    const std::string garbage = Scratch(std::string("garbage") + ext);
    WriteText(garbage, std::string("\x01\x02garbage \xff\xfe not a cloud\n", 24));
    expect_error(garbage, "");
  }
  // Truncated binaries: a good file cut short.
  const PointCloud cloud = RandomCloud(500, true, 11);
  for (const char* ext : {".pcd", ".ply"}) {
    const std::string path = Scratch(std::string("truncated") + ext);
    dishload::SavePointCloud(path, cloud);
    fs::resize_file(path, fs::file_size(path) / 2);  // PCL pads binary PCD to a page: cut into the data
    expect_error(path, "");
  }
  // Truncated ASCII PCD: fewer lines than POINTS says.
  const std::string short_pcd = Scratch("short_ascii.pcd");
  WriteText(short_pcd,
            "VERSION 0.7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nCOUNT 1 1 1\nWIDTH 3\nHEIGHT 1\n"
            "VIEWPOINT 0 0 0 1 0 0 0\nPOINTS 3\nDATA ascii\n1 2 3\n4 5 6\n");
  expect_error(short_pcd, "");
  const std::string short_ply = Scratch("short_ascii.ply");
  WriteText(short_ply,
            "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\nproperty float z\n"
            "end_header\n1 2 3\n4 5 6\n");
  expect_error(short_ply, "");
  // PLY headers that start right and go wrong.
  const std::string ply_bad_header = Scratch("bad_header.ply");
  WriteText(ply_bad_header, "ply\nformat nonsense 7\nelement vertex 2\nproperty float x\nend_header\n1\n2\n");
  expect_error(ply_bad_header, "");
  const std::string ply_no_y = Scratch("no_y.ply");
  WriteText(ply_no_y, "ply\nformat ascii 1.0\nelement vertex 2\nproperty float x\nproperty float z\nend_header\n1 2\n3 4\n");
  expect_error(ply_no_y, "x, y and z");
  const std::string ply_no_vertex = Scratch("no_vertex.ply");
  WriteText(ply_no_vertex, "ply\nformat ascii 1.0\nelement face 0\nproperty list uchar int vertex_indices\nend_header\n");
  expect_error(ply_no_vertex, "vertex");
  // A PCD with no x y z.
  const std::string no_xyz = Scratch("no_xyz.pcd");
  WriteText(no_xyz,
            "VERSION 0.7\nFIELDS a b c\nSIZE 4 4 4\nTYPE F F F\nCOUNT 1 1 1\nWIDTH 1\nHEIGHT 1\n"
            "VIEWPOINT 0 0 0 1 0 0 0\nPOINTS 1\nDATA ascii\n1 2 3\n");
  expect_error(no_xyz, "x, y and z");
  // Malformed XYZ lines.
  const std::string two = Scratch("two_columns.xyz");
  WriteText(two, "1 2 3\n4 5\n");
  expect_error(two, "line 2");
  const std::string mixed = Scratch("mixed_columns.xyz");
  WriteText(mixed, "1 2 3\n4 5 6 0 0 1\n");
  expect_error(mixed, "line 2");
  const std::string word = Scratch("word.xyz");
  WriteText(word, "1 2 3\n1 2 x3\n");
  expect_error(word, "line 2");
  // Unknown extension and directories.
  const std::string obj = Scratch("cloud.obj");
  WriteText(obj, "v 0 0 0\n");
  expect_error(obj, "extension");
  expect_error(fs::path(Scratch("x")).parent_path().string(), "directory");
  // A header-only cloud with no points.
  const std::string zero = Scratch("zero_points.xyz");
  WriteText(zero, "# nothing here\n");
  expect_error(zero, "no points");
  CloudLoadOptions allow;
  allow.allow_empty = true;
  CHECK(dishload::LoadPointCloud(zero, allow).empty());
  CHECK(warnings.messages.empty());
}

TEST_CASE("cloud_io: non-finite points per policy", "[geometry][cloud_io]") {
  PointCloud cloud = RandomCloud(10, true, 12);
  cloud.points[3].y() = std::nan("");
  cloud.points[7].z() = INFINITY;
  cloud.normals[8].x() = std::nan("");
  const std::string path = Scratch("nan.xyz");  // XYZ keeps NaN and inf as text ("nan", "inf")
  dishload::SavePointCloud(path, cloud);
  {
    WarningCatcher warnings;
    try {
      dishload::LoadPointCloud(path);
      FAIL("no exception");
    } catch (const FileError& e) {
      CHECK_THAT(e.what(), Catch::StartsWith(path) && Catch::Contains("point 3"));
    }
    CHECK(warnings.messages.empty());
  }
  {
    WarningCatcher warnings;
    CloudLoadOptions drop;
    drop.non_finite = NonFinitePolicy::kDrop;
    const PointCloud c = dishload::LoadPointCloud(path, drop);
    CHECK(c.size() == 7);
    CHECK(c.has_normals());
    REQUIRE(warnings.messages.size() == 1);
    CHECK_THAT(warnings.messages[0], Catch::Contains("dropped 3 of 10"));
    CHECK(c.points[3] == cloud.points[4]);  // order kept
  }
  // The same through PCD (binary float32 keeps NaN).
  const std::string pcd = Scratch("nan.pcd");
  dishload::SavePointCloud(pcd, cloud);
  CHECK_THROWS_AS(dishload::LoadPointCloud(pcd), FileError);
  {
    WarningCatcher warnings;
    CloudLoadOptions drop;
    drop.non_finite = NonFinitePolicy::kDrop;
    CHECK(dishload::LoadPointCloud(pcd, drop).size() == 7);
    CHECK(warnings.messages.size() == 1);
  }
  // All NaN: empty after dropping, which is an error unless allowed.
  PointCloud all_nan;
  for (int i = 0; i < 4; ++i) all_nan.points.emplace_back(std::nan(""), 0.0, 0.0);
  const std::string all = Scratch("all_nan.ply");
  dishload::SavePointCloud(all, all_nan);
  {
    WarningCatcher warnings;
    CloudLoadOptions drop;
    drop.non_finite = NonFinitePolicy::kDrop;
    CHECK_THROWS_WITH(dishload::LoadPointCloud(all, drop), Catch::StartsWith(all) && Catch::Contains("all 4 points"));
    drop.allow_empty = true;
    CHECK(dishload::LoadPointCloud(all, drop).empty());
  }
  // In memory.
  PointCloud mem = cloud;
  CHECK_THROWS_AS(dishload::HandleNonFinite(&mem, NonFinitePolicy::kReject), dishload::InvalidInput);
  CHECK(mem.size() == 10);
  WarningCatcher warnings;
  CHECK(dishload::HandleNonFinite(&mem, NonFinitePolicy::kDrop) == 3);
  CHECK(mem.size() == 7);
  CHECK(mem.normals.size() == 7);
  CHECK(dishload::HandleNonFinite(&mem, NonFinitePolicy::kReject) == 0);
  CHECK(warnings.messages.size() == 1);
}
