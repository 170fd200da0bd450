// Mesh files: exact save/load round trips, hand-written STL / DAE / glTF / GLB files with known geometry,
// welding of triangle soups into closed meshes, and every kind of bad input naming its file.
#include <cmath>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <sstream>
#include <string>
#include <vector>

#include <Eigen/Geometry>
#include <catch2/catch.hpp>

#include "common/test_util.h"
#include "dishload/core/error.h"
#include "dishload/core/log.h"
#include "dishload/core/random.h"
#include "dishload/geometry/mesh_check.h"
#include "dishload/geometry/mesh_io.h"
#include "dishload/geometry/primitives.h"

using dishload::FileError;
using dishload::LoadMesh;
using dishload::MeshLoadOptions;
using dishload::SaveMesh;
using dishload::TriangleMesh;

namespace {

namespace fs = std::filesystem;

// A fresh path in the scratch directory; names are unique per test (prefix "mesh_io_").
std::string Scratch(const std::string& name) {
  const std::string path = dishload::test::ScratchDir() + "/mesh_io_" + name;
  std::error_code ec;
  fs::remove(path, ec);
  return path;
}

void WriteFile(const std::string& path, const std::string& bytes) {
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
  REQUIRE(out.good());
}

std::string ReadFile(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
}

template <typename T>
void Put(std::string* out, T value) {  // little-endian host (x86-64, aarch64)
  char b[sizeof(T)];
  std::memcpy(b, &value, sizeof(T));
  out->append(b, sizeof(T));
}

// Binary STL of the mesh's triangles (each with its own three float corners; normals left zero).
std::string BinaryStl(const TriangleMesh& m) {
  std::string out(80, ' ');
  Put<std::uint32_t>(&out, static_cast<std::uint32_t>(m.num_triangles()));
  for (int f = 0; f < m.num_triangles(); ++f) {
    for (int k = 0; k < 3; ++k) Put<float>(&out, 0.0f);
    for (int k = 0; k < 3; ++k)
      for (int a = 0; a < 3; ++a) Put<float>(&out, static_cast<float>(m.corner(f, k)[a]));
    Put<std::uint16_t>(&out, 0);
  }
  return out;
}

std::string AsciiStl(const TriangleMesh& m) {
  std::ostringstream os;
  os.precision(9);
  os << "solid test\n";
  for (int f = 0; f < m.num_triangles(); ++f) {
    os << "  facet normal 0 0 0\n    outer loop\n";
    for (int k = 0; k < 3; ++k) os << "      vertex " << m.corner(f, k).transpose() << "\n";
    os << "    endloop\n  endfacet\n";
  }
  os << "endsolid test\n";
  return os.str();
}

std::string Base64(const std::string& in) {
  static const char* k = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  std::string out;
  std::size_t i = 0;
  for (; i + 2 < in.size(); i += 3) {
    const std::uint32_t v = (static_cast<unsigned char>(in[i]) << 16) | (static_cast<unsigned char>(in[i + 1]) << 8) |
                            static_cast<unsigned char>(in[i + 2]);
    for (int s = 18; s >= 0; s -= 6) out += k[(v >> s) & 63];
  }
  if (i + 1 == in.size()) {
    const std::uint32_t v = static_cast<unsigned char>(in[i]) << 16;
    out += k[(v >> 18) & 63];
    out += k[(v >> 12) & 63];
    out += "==";
  } else if (i + 2 == in.size()) {
    const std::uint32_t v = (static_cast<unsigned char>(in[i]) << 16) | (static_cast<unsigned char>(in[i + 1]) << 8);
    out += k[(v >> 18) & 63];
    out += k[(v >> 12) & 63];
    out += k[(v >> 6) & 63];
    out += '=';
  }
  return out;
}

// glTF 2.0 JSON for one indexed mesh (float32 positions, uint16 indices) under a parent node with
// `parent` (a JSON node body such as "\"translation\": [1, 2, 3]") and a child node carrying the mesh with
// `child`. `uri` is empty for GLB (the buffer is the BIN chunk).
std::string GltfJson(const TriangleMesh& m, const std::string& parent, const std::string& child, const std::string& bin,
                     const std::string& uri) {
  Eigen::Vector3d lo, hi;
  m.CalcBounds(&lo, &hi);
  const std::size_t pos_bytes = 12 * static_cast<std::size_t>(m.num_vertices());
  std::ostringstream os;
  os << "{\"asset\": {\"version\": \"2.0\"}, \"scene\": 0, \"scenes\": [{\"nodes\": [0]}],\n"
     << " \"nodes\": [{\"children\": [1]" << (parent.empty() ? "" : ", ") << parent << "}, {\"mesh\": 0"
     << (child.empty() ? "" : ", ") << child << "}],\n"
     << " \"meshes\": [{\"primitives\": [{\"attributes\": {\"POSITION\": 0}, \"indices\": 1, \"mode\": 4}]}],\n"
     << " \"buffers\": [{\"byteLength\": " << bin.size();
  if (!uri.empty()) os << ", \"uri\": \"" << uri << "\"";
  os << "}],\n \"bufferViews\": [{\"buffer\": 0, \"byteOffset\": 0, \"byteLength\": " << pos_bytes
     << ", \"target\": 34962}, {\"buffer\": 0, \"byteOffset\": " << pos_bytes
     << ", \"byteLength\": " << bin.size() - pos_bytes << ", \"target\": 34963}],\n"
     << " \"accessors\": [{\"bufferView\": 0, \"componentType\": 5126, \"count\": " << m.num_vertices()
     << ", \"type\": \"VEC3\", \"min\": [" << lo.x() << ", " << lo.y() << ", " << lo.z() << "], \"max\": [" << hi.x()
     << ", " << hi.y() << ", " << hi.z() << "]},\n"
     << "   {\"bufferView\": 1, \"componentType\": 5123, \"count\": " << 3 * m.num_triangles()
     << ", \"type\": \"SCALAR\"}]}\n";
  return os.str();
}

std::string GltfBuffer(const TriangleMesh& m) {
  std::string bin;
  for (const Eigen::Vector3d& v : m.vertices)
    for (int a = 0; a < 3; ++a) Put<float>(&bin, static_cast<float>(v[a]));
  for (const Eigen::Vector3i& t : m.triangles)
    for (int k = 0; k < 3; ++k) Put<std::uint16_t>(&bin, static_cast<std::uint16_t>(t[k]));
  while (bin.size() % 4) bin += '\0';
  return bin;
}

std::string Glb(const std::string& json_in, const std::string& bin) {
  std::string json = json_in;
  while (json.size() % 4) json += ' ';
  std::string out;
  Put<std::uint32_t>(&out, 0x46546C67u);  // "glTF"
  Put<std::uint32_t>(&out, 2u);
  Put<std::uint32_t>(&out, static_cast<std::uint32_t>(12 + 8 + json.size() + 8 + bin.size()));
  Put<std::uint32_t>(&out, static_cast<std::uint32_t>(json.size()));
  Put<std::uint32_t>(&out, 0x4E4F534Au);  // "JSON"
  out += json;
  Put<std::uint32_t>(&out, static_cast<std::uint32_t>(bin.size()));
  Put<std::uint32_t>(&out, 0x004E4942u);  // "BIN\0"
  out += bin;
  return out;
}

// The same triangles with every corner its own vertex.
TriangleMesh Soup(const TriangleMesh& m) {
  TriangleMesh soup;
  for (int f = 0; f < m.num_triangles(); ++f) {
    for (int k = 0; k < 3; ++k) soup.vertices.push_back(m.corner(f, k));
    soup.triangles.emplace_back(3 * f, 3 * f + 1, 3 * f + 2);
  }
  return soup;
}

// Expects LoadMesh(path) to throw a FileError that names the file and says `what`.
void ExpectFileError(const std::string& path, const std::string& what) {
  CAPTURE(path, what);
  try {
    LoadMesh(path);
    FAIL("no exception");
  } catch (const FileError& e) {
    CHECK(e.path() == path);
    CHECK(std::string(e.what()).rfind(path, 0) == 0);
    CHECK_THAT(e.what(), Catch::Contains(what));
  }
}

struct CaptureWarnings {
  std::vector<std::string> messages;
  dishload::WarningSink previous;
  CaptureWarnings() {
    previous = dishload::SetWarningSink([this](const std::string& m) { messages.push_back(m); });
  }
  ~CaptureWarnings() { dishload::SetWarningSink(previous); }
};

}  // namespace

TEST_CASE("mesh_io: OBJ and PLY round trips are exact and deterministic", "[geometry][mesh_io]") {
  CaptureWarnings warnings;
  dishload::Pcg32 rng(dishload::test::TestSeed(), 21);
  TriangleMesh torus = dishload::MakeTorus(0.1, 0.03, 24, 12);
  torus.Transform(rng.Rotation().toRotationMatrix(), rng.UniformInBox({-1, -1, -1}, {1, 1, 1}));
  // Awkward doubles: tiny, huge, negative zero, values with 17 significant digits (welding off, because a
  // 1e-9 m tolerance cannot hash a 1e300 m coordinate).
  TriangleMesh odd;
  odd.vertices = {{1e-300, -0.0, 0.1}, {1e300, 1.0 / 3.0, -2.5e-17}, {std::nextafter(1.0, 2.0), M_PI, -1e-5},
                  {4.9e-324, 123456789.123456789, -7.0}};
  odd.triangles = {{0, 1, 2}, {0, 2, 3}, {3, 2, 1}};
  MeshLoadOptions no_weld;
  no_weld.weld_tolerance = -1.0;
  for (const std::string ext : {".obj", ".ply", ".OBJ"}) {
    CAPTURE(ext);
    for (const auto& [name, mesh, options] : {std::make_tuple("torus", torus, MeshLoadOptions{}),
                                             std::make_tuple("odd", odd, no_weld)}) {
      CAPTURE(name);
      const std::string path = Scratch(std::string("roundtrip_") + name + ext);
      SaveMesh(path, mesh);
      const TriangleMesh back = LoadMesh(path, options);
      REQUIRE(back.num_vertices() == mesh.num_vertices());
      REQUIRE(back.num_triangles() == mesh.num_triangles());
      int different = 0;
      for (int v = 0; v < mesh.num_vertices(); ++v) {
        // Bit-for-bit, -0.0 included.
        if (std::memcmp(back.vertices[v].data(), mesh.vertices[v].data(), 3 * sizeof(double)) != 0) ++different;
      }
      CHECK(different == 0);
      CHECK(back.triangles == mesh.triangles);
      // Saving again, over the existing file and to a second name, gives the same bytes.
      const std::string bytes = ReadFile(path);
      SaveMesh(path, back);
      CHECK(ReadFile(path) == bytes);
      const std::string again = Scratch(std::string("roundtrip_again_") + name + ext);
      SaveMesh(again, mesh);
      CHECK(ReadFile(again) == bytes);
    }
  }
  // The temporary files are gone (only this test's files: others may be saving in parallel).
  for (const auto& entry : fs::directory_iterator(dishload::test::ScratchDir())) {
    const std::string name = entry.path().filename().string();
    if (name.rfind("mesh_io_roundtrip", 0) == 0) CHECK(name.find(".tmp.") == std::string::npos);
  }
  CHECK(warnings.messages.empty());
}

TEST_CASE("mesh_io: binary and ascii STL of a box weld into the closed box", "[geometry][mesh_io]") {
  CaptureWarnings warnings;
  const TriangleMesh box = dishload::MakeBox({0.3, 0.2, 0.1});
  for (const bool binary : {true, false}) {
    CAPTURE(binary);
    const std::string path = Scratch(binary ? "box_binary.stl" : "box_ascii.stl");
    WriteFile(path, binary ? BinaryStl(box) : AsciiStl(box));
    const TriangleMesh m = LoadMesh(path);
    CHECK(m.num_vertices() == 8);
    CHECK(m.num_triangles() == 12);
    const dishload::MeshReport r = dishload::CheckMesh(m);
    CHECK(r.is_watertight());
    // STL stores floats: 1e-6 relative.
    CHECK(r.signed_volume == Approx(0.006).epsilon(1e-6));
    Eigen::Vector3d lo, hi;
    m.CalcBounds(&lo, &hi);
    CHECK((hi - Eigen::Vector3d(0.15, 0.1, 0.05)).norm() < 1e-7);
    CHECK((lo + Eigen::Vector3d(0.15, 0.1, 0.05)).norm() < 1e-7);
    // Without welding it stays a soup of 36 corners, every edge open.
    MeshLoadOptions no_weld;
    no_weld.weld_tolerance = -1.0;
    const TriangleMesh soup = LoadMesh(path, no_weld);
    CHECK(soup.num_vertices() == 36);
    CHECK(dishload::CheckMesh(soup).boundary_edges.size() == 36);
    // Scale applies to every vertex.
    MeshLoadOptions mm;
    mm.scale = 0.001;
    const TriangleMesh small = LoadMesh(path, mm);
    CHECK(dishload::CheckMesh(small).signed_volume == Approx(0.006e-9).epsilon(1e-6));
  }
  CHECK(warnings.messages.empty());
}

TEST_CASE("mesh_io: welding closes a jittered triangle soup, deterministically", "[geometry][mesh_io]") {
  CaptureWarnings warnings;
  dishload::Pcg32 rng(dishload::test::TestSeed(), 22);
  const TriangleMesh sphere = dishload::MakeSphere(0.1, 24, 12);
  TriangleMesh soup = Soup(sphere);
  const TriangleMesh exact_soup = soup;
  for (Eigen::Vector3d& v : soup.vertices) v += 1e-7 * rng.UnitVector() * rng.Uniform();  // within 1e-7
  const std::string path = Scratch("jittered_soup.obj");
  SaveMesh(path, soup);
  MeshLoadOptions options;
  options.weld_tolerance = 1e-6;
  const TriangleMesh welded = LoadMesh(path, options);
  CHECK(welded.num_vertices() == sphere.num_vertices());
  CHECK(welded.num_triangles() == sphere.num_triangles());
  CHECK(dishload::CheckMesh(welded).is_watertight());
  // Each welded vertex is the first soup corner (in file order) at that place, unmoved.
  int unmatched = 0;
  for (const Eigen::Vector3d& v : welded.vertices) {
    if (std::find(soup.vertices.begin(), soup.vertices.end(), v) == soup.vertices.end()) ++unmatched;
  }
  CHECK(unmatched == 0);
  CHECK(LoadMesh(path, options).vertices == welded.vertices);
  // The default tolerance (1e-9) does not bridge 1e-7 of jitter; 0 merges exact duplicates only.
  CHECK_FALSE(dishload::CheckMesh(LoadMesh(path)).is_watertight());
  const std::string exact_path = Scratch("exact_soup.obj");
  SaveMesh(exact_path, exact_soup);
  MeshLoadOptions exact;
  exact.weld_tolerance = 0.0;
  CHECK(dishload::CheckMesh(LoadMesh(exact_path, exact)).is_watertight());
  CHECK_FALSE(dishload::CheckMesh(LoadMesh(path, exact)).is_watertight());
  CHECK(warnings.messages.empty());
  // A tolerance larger than a triangle collapses it: dropped, with a warning naming the file.
  TriangleMesh sliver = dishload::MakeBox({1, 1, 1});
  sliver.vertices.push_back({0.5, 0.5, 0.5});
  sliver.vertices.push_back({0.5 + 1e-8, 0.5, 0.5});
  sliver.vertices.push_back({0.5, 0.5 + 1e-8, 0.5});
  sliver.triangles.emplace_back(8, 9, 10);
  const std::string sliver_path = Scratch("sliver.obj");
  SaveMesh(sliver_path, sliver);
  const TriangleMesh cleaned = LoadMesh(sliver_path, options);
  CHECK(cleaned.num_triangles() == 12);
  CHECK(cleaned.num_vertices() == 8);
  REQUIRE(warnings.messages.size() == 1);
  CHECK_THAT(warnings.messages[0], Catch::Contains(sliver_path) && Catch::Contains("dropped 1 of 13"));
}

TEST_CASE("mesh_io: OBJ polygons, negative indices and texture/normal references", "[geometry][mesh_io]") {
  const std::string path = Scratch("polygons.obj");
  WriteFile(path,
            "# a unit square as a quad and a triangle fan with relative indices\r\n"
            "o square\nv 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nvt 0 0\nvn 0 0 1\n"
            "f 1/1/1 2/1/1 3/1/1 4/1/1\n"
            "v 0 0 1\nv 1 0 1\nv 1 1 1\n"
            "f -3//1 -2//1 -1//1\n");
  const TriangleMesh m = LoadMesh(path);
  CHECK(m.num_vertices() == 7);
  REQUIRE(m.num_triangles() == 3);
  CHECK(m.triangles[0] == Eigen::Vector3i(0, 1, 2));
  CHECK(m.triangles[1] == Eigen::Vector3i(0, 2, 3));
  CHECK(m.triangles[2] == Eigen::Vector3i(4, 5, 6));
  CHECK(m.CalcArea() == Approx(1.5).epsilon(1e-15));

  // A concave L (area 3) starting at a corner that cannot see the whole polygon: a fan from there would
  // cover the notch; ear clipping gives four triangles, all facing +z, covering exactly the L. In the
  // plane x = 1 with the normal along +x, to exercise the projection.
  const std::string l_path = Scratch("concave_l.obj");
  WriteFile(l_path,
            "v 1 2 1\nv 1 1 1\nv 1 1 2\nv 1 0 2\nv 1 0 0\nv 1 2 0\n"
            "f 1 2 3 4 5 6\n");
  const TriangleMesh l = LoadMesh(l_path);
  REQUIRE(l.num_triangles() == 4);
  CHECK(l.CalcArea() == Approx(3.0).epsilon(1e-15));
  for (int f = 0; f < 4; ++f) {
    CAPTURE(f);
    CHECK((l.corner(f, 1) - l.corner(f, 0)).cross(l.corner(f, 2) - l.corner(f, 0)).x() > 0.0);
  }
}

TEST_CASE("mesh_io: PLY in ascii and big endian, with extra properties and elements", "[geometry][mesh_io]") {
  // A unit square as one quad: vertices with normals and colours, faces with a second list, an extra element.
  const std::string header_tail =
      "comment written by hand\n"
      "element vertex 4\nproperty float nx\nproperty double x\nproperty double y\nproperty double z\n"
      "property uchar red\n"
      "element face 1\nproperty list uchar uint vertex_indices\nproperty list uchar float texcoord\n"
      "element edge 1\nproperty int vertex1\nproperty int vertex2\nend_header\n";
  const double xyz[4][3] = {{0, 0, 0}, {1, 0, 0}, {1, 1, 0.125}, {0, 1, 0}};
  const std::string ascii_path = Scratch("square_ascii.ply");
  {
    std::ostringstream os;
    os << "ply\nformat ascii 1.0\n" << header_tail;
    for (const auto& v : xyz) os << "0.5 " << v[0] << " " << v[1] << " " << v[2] << " 255\n";
    os << "4 0 1 2 3 2 0.5 0.5\n0 1\n";
    WriteFile(ascii_path, os.str());
  }
  const std::string big_path = Scratch("square_big_endian.ply");
  {
    std::string out = "ply\r\nformat binary_big_endian 1.0\n" + header_tail;
    auto put_be = [&out](auto value) {
      char b[sizeof(value)];
      std::memcpy(b, &value, sizeof(value));
      for (int i = static_cast<int>(sizeof(value)) - 1; i >= 0; --i) out += b[i];
    };
    for (const auto& v : xyz) {
      put_be(0.5f);
      for (int a = 0; a < 3; ++a) put_be(v[a]);
      put_be(static_cast<std::uint8_t>(255));
    }
    put_be(static_cast<std::uint8_t>(4));
    for (std::uint32_t i = 0; i < 4; ++i) put_be(i);
    put_be(static_cast<std::uint8_t>(2));
    put_be(0.5f);
    put_be(0.5f);
    put_be(std::int32_t{0});
    put_be(std::int32_t{1});
    WriteFile(big_path, out);
  }
  for (const std::string& path : {ascii_path, big_path}) {
    CAPTURE(path);
    const TriangleMesh m = LoadMesh(path);
    REQUIRE(m.num_vertices() == 4);
    REQUIRE(m.num_triangles() == 2);
    for (int v = 0; v < 4; ++v) CHECK(m.vertices[v] == Eigen::Vector3d(xyz[v][0], xyz[v][1], xyz[v][2]));
    CHECK(m.triangles[0] == Eigen::Vector3i(0, 1, 2));
    CHECK(m.triangles[1] == Eigen::Vector3i(0, 2, 3));
  }
}

TEST_CASE("mesh_io: Collada honours its unit, keeps its axes, applies and merges node transforms",
          "[geometry][mesh_io]") {
  // A box in centimetres (edges 30 x 20 x 10 cm), Z up, instanced twice: translated by (100, 0, 0) cm and
  // rotated 90 degrees about z.
  const TriangleMesh box = dishload::MakeBox({30, 20, 10});
  std::ostringstream pos, idx;
  for (const Eigen::Vector3d& v : box.vertices) pos << v.transpose() << " ";
  for (const Eigen::Vector3i& t : box.triangles) idx << t.transpose() << " ";
  std::ostringstream dae;
  dae << R"(<?xml version="1.0" encoding="utf-8"?>
<COLLADA xmlns="http://www.collada.org/2005/11/COLLADASchema" version="1.4.1">
  <asset><unit name="centimeter" meter="0.01"/><up_axis>Z_UP</up_axis></asset>
  <library_geometries><geometry id="box" name="box"><mesh>
    <source id="box-pos"><float_array id="box-pos-array" count="24">)"
      << pos.str() << R"(</float_array>
      <technique_common><accessor source="#box-pos-array" count="8" stride="3">
        <param name="X" type="float"/><param name="Y" type="float"/><param name="Z" type="float"/>
      </accessor></technique_common></source>
    <vertices id="box-vtx"><input semantic="POSITION" source="#box-pos"/></vertices>
    <triangles count="12"><input semantic="VERTEX" source="#box-vtx" offset="0"/><p>)"
      << idx.str() << R"(</p></triangles>
  </mesh></geometry></library_geometries>
  <library_visual_scenes><visual_scene id="scene">
    <node id="a" name="a"><translate>100 0 0</translate><instance_geometry url="#box"/></node>
    <node id="b" name="b"><rotate>0 0 1 90</rotate><instance_geometry url="#box"/></node>
  </visual_scene></library_visual_scenes>
  <scene><instance_visual_scene url="#scene"/></scene>
</COLLADA>
)";
  const std::string path = Scratch("two_boxes.dae");
  WriteFile(path, dae.str());
  const TriangleMesh m = LoadMesh(path);
  CHECK(m.num_vertices() == 16);
  CHECK(m.num_triangles() == 24);
  const dishload::MeshReport r = dishload::CheckMesh(m);
  CHECK(r.is_watertight());
  CHECK(r.num_components == 2);
  CHECK(r.signed_volume == Approx(2 * 0.3 * 0.2 * 0.1).epsilon(1e-6));
  // First instance: x in [0.85, 1.15], y in [-0.1, 0.1], z in [-0.05, 0.05] (metres, z still up).
  // Second: rotated, x in [-0.1, 0.1], y in [-0.15, 0.15].
  Eigen::Vector3d lo, hi;
  m.CalcBounds(&lo, &hi);
  CHECK((lo - Eigen::Vector3d(-0.1, -0.15, -0.05)).norm() < 1e-6);
  CHECK((hi - Eigen::Vector3d(1.15, 0.15, 0.05)).norm() < 1e-6);
}

TEST_CASE("mesh_io: glTF and GLB with nested node transforms, mirrored nodes keep outward winding",
          "[geometry][mesh_io]") {
  const TriangleMesh box = dishload::MakeBox({0.3, 0.2, 0.1});
  const std::string bin = GltfBuffer(box);
  struct Case {
    const char* name;
    std::string parent, child;
    Eigen::Vector3d scale, translation;
  };
  const std::vector<Case> cases = {
      {"scaled", "\"translation\": [1.0, 2.0, 3.0]", "\"scale\": [2.0, 2.0, 2.0]", {2, 2, 2}, {1, 2, 3}},
      {"mirrored", "\"translation\": [0.0, 0.0, 1.0]", "\"scale\": [-1.0, 1.0, 1.0]", {-1, 1, 1}, {0, 0, 1}},
  };
  for (const Case& c : cases) {
    for (const bool binary : {false, true}) {
      CAPTURE(c.name, binary);
      const std::string path = Scratch(std::string("box_") + c.name + (binary ? ".glb" : ".gltf"));
      if (binary) {
        WriteFile(path, Glb(GltfJson(box, c.parent, c.child, bin, ""), bin));
      } else {
        WriteFile(path, GltfJson(box, c.parent, c.child, bin, "data:application/octet-stream;base64," + Base64(bin)));
      }
      const TriangleMesh m = LoadMesh(path);
      CHECK(m.num_vertices() == 8);
      CHECK(m.num_triangles() == 12);
      const dishload::MeshReport r = dishload::CheckMesh(m);
      CHECK(r.is_watertight());
      CHECK(r.signed_volume == Approx(0.006 * std::abs(c.scale.prod())).epsilon(1e-6));  // positive: outward
      Eigen::Vector3d lo, hi;
      m.CalcBounds(&lo, &hi);
      const Eigen::Vector3d half = 0.5 * Eigen::Vector3d(0.3, 0.2, 0.1).cwiseProduct(c.scale.cwiseAbs());
      CHECK((lo - (c.translation - half)).norm() < 1e-6);
      CHECK((hi - (c.translation + half)).norm() < 1e-6);
    }
  }
}

TEST_CASE("mesh_io: bad files throw FileError naming the file", "[geometry][mesh_io]") {
  dishload::Pcg32 rng(dishload::test::TestSeed(), 23);
  ExpectFileError(Scratch("does_not_exist.obj"), "does not exist");
  ExpectFileError(dishload::test::ScratchDir(), "directory");

  std::string garbage(4096, '\0');
  for (char& c : garbage) c = static_cast<char>(rng.Below(256));
  for (const std::string ext : {".obj", ".stl", ".ply", ".dae", ".glb", ".gltf", ".xyz"}) {
    const std::string path = Scratch("garbage" + ext);
    WriteFile(path, garbage);
    ExpectFileError(path, "");
  }
  const std::string empty = Scratch("empty.obj");
  WriteFile(empty, "");
  ExpectFileError(empty, "empty");
  const std::string no_faces = Scratch("no_faces.obj");
  WriteFile(no_faces, "# just vertices\nv 0 0 0\nv 1 0 0\nv 0 1 0\n");
  ExpectFileError(no_faces, "no triangles");

  const std::string nan = Scratch("nan_vertex.obj");
  WriteFile(nan, "v 0 0 0\nv nan 0 0\nv 0 1 0\nf 1 2 3\n");
  ExpectFileError(nan, "vertex 1 (line 2) is not finite: nan 0 0");
  const std::string bad_index = Scratch("bad_index.obj");
  WriteFile(bad_index, "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 4\n");
  ExpectFileError(bad_index, "line 4: face index 4 is out of range");
  const std::string bad_number = Scratch("bad_number.obj");
  WriteFile(bad_number, "v 0 0 0\nv 1 zero 0\n");
  ExpectFileError(bad_number, "line 2");

  // Truncated binary files: a box's STL and PLY cut in half, and a PLY whose header promises more.
  const TriangleMesh box = dishload::MakeBox({1, 1, 1});
  const std::string stl = BinaryStl(box);
  const std::string cut_stl = Scratch("truncated.stl");
  WriteFile(cut_stl, stl.substr(0, stl.size() / 2));
  ExpectFileError(cut_stl, "");
  const std::string full_ply = Scratch("full.ply");
  SaveMesh(full_ply, box);
  const std::string ply = ReadFile(full_ply);
  const std::string cut_ply = Scratch("truncated.ply");
  WriteFile(cut_ply, ply.substr(0, ply.size() - 20));
  ExpectFileError(cut_ply, "truncated");
  const std::string no_ply = Scratch("not_a.ply");
  WriteFile(no_ply, "solid box\nendsolid\n");
  ExpectFileError(no_ply, "not a PLY file");
  const std::string header_cut = Scratch("header_cut.ply");
  WriteFile(header_cut, ply.substr(0, ply.find("element face")));
  ExpectFileError(header_cut, "no 'end_header' line");
  // A DAE without any geometry, an STL that only has a header.
  const std::string empty_dae = Scratch("no_geometry.dae");
  WriteFile(empty_dae,
            "<?xml version=\"1.0\"?><COLLADA xmlns=\"http://www.collada.org/2005/11/COLLADASchema\" "
            "version=\"1.4.1\"><asset/><library_visual_scenes><visual_scene id=\"s\"/></library_visual_scenes>"
            "<scene><instance_visual_scene url=\"#s\"/></scene></COLLADA>");
  ExpectFileError(empty_dae, "no triangles");
  const std::string header_stl = Scratch("header_only.stl");
  WriteFile(header_stl, stl.substr(0, 84 - 4) + std::string(4, '\0'));
  ExpectFileError(header_stl, "");

  // Bad options and bad meshes to save.
  CHECK_THROWS_AS(LoadMesh(full_ply, MeshLoadOptions{0.0, 1e-9}), dishload::InvalidInput);
  CHECK_THROWS_AS(LoadMesh(full_ply, MeshLoadOptions{1.0, std::nan("")}), dishload::InvalidInput);
  CHECK_THROWS_AS(SaveMesh(Scratch("box.stl"), box), FileError);
  CHECK_THROWS_AS(SaveMesh(dishload::test::ScratchDir() + "/no/such/dir/box.obj", box), FileError);
  TriangleMesh nan_box = box;
  nan_box.vertices[0].x() = std::nan("");
  const std::string nan_out = Scratch("nan_box.obj");
  CHECK_THROWS_WITH(SaveMesh(nan_out, nan_box), Catch::Contains("vertex 0"));
  CHECK_FALSE(fs::exists(nan_out));
}
