// scan_scene: synthetic range scans of a mesh by one of the range-sensor presets or a parameter file.
//
//   scan_scene --sensor swissranger --mesh FILE [--pose x,y,z,roll,pitch,yaw] [--views N] --out PREFIX
//
// The mesh sits at the origin of W. The sensor's optical frame S (z forward, x right, y down) is at
// --pose: position in metres and R_WS = Rz(yaw) Ry(pitch) Rx(roll), angles in degrees; without --pose it
// looks at the mesh's bounding-box centre from far enough to see the whole box, from the direction
// (1, -1, 1). --views N > 1 swings the sensor about the vertical axis (W's z) through that centre in N equal
// steps (a turntable). View k writes PREFIX_k.png (depth along S's z in millimetres, 16-bit, 0 for no
// return), PREFIX_k.pcd (the organised cloud in W, NaN for no return) and, with --pfm, PREFIX_k.pfm (float
// metres, NaN for no return). A view with no return is written and reported; it is not an error.
// Exit 1 with the message for a bad file (mesh or parameter file), 2 for bad usage.
#include <cmath>
#include <cstdio>
#include <sstream>

#include <omp.h>

#include "common/cli.h"
#include "dishload/core/error.h"
#include "dishload/geometry/mesh_io.h"
#include "dishload/sensor/range_image_io.h"
#include "dishload/sensor/range_sensor.h"

using namespace dishload;

namespace {

Eigen::Isometry3d ParsePose(const std::string& text) {
  const std::vector<double> v = cli::ParseNumberList("pose", text, 6);  // x, y, z, roll, pitch, yaw
  const double deg = M_PI / 180.0;
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  X.linear() = (Eigen::AngleAxisd(v[5] * deg, Eigen::Vector3d::UnitZ()) *
                Eigen::AngleAxisd(v[4] * deg, Eigen::Vector3d::UnitY()) *
                Eigen::AngleAxisd(v[3] * deg, Eigen::Vector3d::UnitX()))
                   .toRotationMatrix();
  X.translation() = Eigen::Vector3d(v[0], v[1], v[2]);
  return X;
}

int Main(int argc, char** argv) {
  cli::CommandLine cl("scan_scene", "Writes synthetic range scans (depth PNG, organised PCD) of a mesh.");
  cl.AddString("sensor", "swissranger", "preset: swissranger, bumblebee or laser_line");
  cl.AddString("sensor-file", "", "key = value parameter file (overrides --sensor)");
  cl.AddString("mesh", "", "mesh file (OBJ, PLY, STL, ...), placed at the origin of W");
  cl.AddString("pose", "", "sensor pose x,y,z,roll,pitch,yaw (m, degrees); default: looking at the mesh");
  cl.AddInt("views", 1, "number of turntable views about the vertical axis through the mesh's centre");
  cl.AddInt("seed", -1, "noise seed (default: the sensor's)");
  cl.AddInt("threads", 0, "OpenMP threads (0: all)");
  cl.AddFlag("no-noise", "exact ray-cast depths: no noise, no flying pixels");
  cl.AddFlag("pfm", "also write PREFIX_k.pfm (float depths)");
  cl.AddString("out", "", "output prefix");
  if (!cl.Parse(argc, argv)) return 0;
  if (cl.GetString("mesh").empty()) throw cli::UsageError("--mesh is required");
  if (cl.GetString("out").empty()) throw cli::UsageError("--out is required");
  const long long views = cl.GetInt("views");
  if (views < 1 || views > 10000) throw cli::UsageError("--views must be in [1, 10000], got " + std::to_string(views));
  const long long threads = cl.GetInt("threads");
  if (threads < 0 || threads > 1024) throw cli::UsageError("--threads must be in [0, 1024]");

  RangeSensorConfig config;
  if (!cl.GetString("sensor-file").empty()) {
    config = LoadRangeSensorConfig(cl.GetString("sensor-file"));
  } else {
    try {
      config = RangeSensorPreset(cl.GetString("sensor"));
    } catch (const InvalidInput& e) {
      throw cli::UsageError(std::string("--sensor: ") + e.what());
    }
  }
  if (cl.Given("seed")) {
    if (cl.GetInt("seed") < 0) throw cli::UsageError("--seed must be >= 0");
    config.seed = static_cast<std::uint64_t>(cl.GetInt("seed"));
  }
  if (cl.GetFlag("no-noise")) config = config.WithoutNoise();
  const RangeSensor sensor(config);

  const TriangleMesh mesh = LoadMesh(cl.GetString("mesh"));
  Eigen::Vector3d lo, hi;
  mesh.CalcBounds(&lo, &hi);
  const Eigen::Vector3d p_WC = 0.5 * (lo + hi);
  const std::vector<SceneMesh> scene = {{std::make_shared<const MeshTree>(MeshTree::Build(mesh)),
                                         Eigen::Isometry3d::Identity()}};
  Eigen::Isometry3d X_WS0;
  if (cl.Given("pose")) {
    X_WS0 = ParsePose(cl.GetString("pose"));
  } else {
    // Far enough that the bounding sphere fits the narrower half field of view, with 10% to spare.
    const double radius = 0.5 * (hi - lo).norm();
    const double half_fov = 0.5 * std::min(config.hfov_deg, config.vfov_deg) * M_PI / 180.0;
    const double distance = 1.1 * radius / std::sin(half_fov);
    X_WS0 = CalcLookAtPose(p_WC + distance * Eigen::Vector3d(1, -1, 1).normalized(), p_WC);
  }
  std::vector<double> theta;
  for (long long k = 0; k < views; ++k) theta.push_back(2 * M_PI * static_cast<double>(k) / static_cast<double>(views));
  const std::vector<Eigen::Isometry3d> X_WS = CalcTurntablePoses(X_WS0, p_WC, theta);

  std::printf("sensor %s (%s): %d x %d, %.1f x %.1f deg, range [%.2f, %.2f] m; mesh %s (%d triangles)\n",
              config.name.c_str(), ToString(config.kind), config.width, config.height, config.hfov_deg,
              config.vfov_deg, config.min_range, config.max_range, cl.GetString("mesh").c_str(),
              mesh.num_triangles());
  const std::string prefix = cl.GetString("out");
  for (std::size_t k = 0; k < X_WS.size(); ++k) {
    const double t0 = omp_get_wtime();
    const RangeScan scan = sensor.Scan(scene, X_WS[k], static_cast<int>(k), static_cast<int>(threads));
    const double elapsed = omp_get_wtime() - t0;
    const std::string base = prefix + "_" + std::to_string(k);
    SaveDepthPng(base + ".png", scan);
    SaveOrganizedPcd(base + ".pcd", scan);
    if (cl.GetFlag("pfm")) SaveDepthPfm(base + ".pfm", scan);
    const Eigen::Vector3d p = X_WS[k].translation();
    std::printf("view %zu: sensor at (%.3f, %.3f, %.3f), %d of %d pixels returned%s, %.3f s -> %s.png, %s.pcd%s\n", k,
                p.x(), p.y(), p.z(), scan.num_valid, scan.width * scan.height,
                scan.num_valid == 0 ? " (no return: the mesh is out of view or range)" : "", elapsed, base.c_str(),
                base.c_str(), cl.GetFlag("pfm") ? (", " + base + ".pfm").c_str() : "");
  }
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  return cli::Run("scan_scene", [&] { return Main(argc, argv); });
}
