// peer_validate: our side of the peer comparison (bench/peers/run_peers.py). Reads a candidate list, runs our
// PlacementValidator on each candidate on one thread against the rack's bundled sampled cloud, and writes
// per candidate our label, reason, deviation, wall and thread CPU time and the start pose S0 (so that the peer engines
// release the object at exactly the same pose), plus a JSON sidecar with everything the peers need to
// reproduce the drop: mass properties, friction, time step and the rest and acceptance criteria.
//
// Candidate CSV (input), header line then one candidate per line:
//   id,object,rack,x,y,z,yaw_deg,seed
//   object: a manifest name (assets/objects/manifest.csv); rack: <dishwasher>/<rack>, e.g. dw1/lower;
//   (x, y, z): the placing point p_WX in the dishwasher's world frame W, m; yaw_deg: rotation about W's z;
//   seed: the seed of the generator that drew the candidate (recorded, not used).
// Orientation: R_WM = Rz(yaw) R_WP R_PO, with R_PO the class's base placing rotation (manifest) and R_WP the
// rack-slot frame (x along the rack's first tine row, z up), as gen_training and validate_placements use.
// Friction: the pair coefficient is max(object, rack) (SimConfig::friction_rule = kMax) with the rack at the
// object's coefficient, so it is the object's manifest coefficient; restitution 0.
#include <time.h>

#include <cmath>
#include <cstdio>
#include <fstream>
#include <map>
#include <sstream>

#include "bench_util.h"
#include "common/cli.h"
#include "dishload/assets/dishwasher.h"
#include "dishload/assets/scene.h"
#include "dishload/core/error.h"
#include "dishload/core/file_util.h"
#include "dishload/geometry/cloud_io.h"
#include "dishload/geometry/mesh_io.h"
#include "dishload/sim/placement.h"

using namespace dishload;

namespace {

struct Candidate {
  std::string id, object, rack;
  Eigen::Vector3d p_WX{Eigen::Vector3d::Zero()};
  double yaw_deg{0.0};
  std::string seed;
};

const char* kHeader = "id,object,rack,x,y,z,yaw_deg,seed";

std::vector<std::string> SplitCsv(const std::string& line) {
  std::vector<std::string> out;
  std::stringstream ss(line);
  std::string f;
  while (std::getline(ss, f, ',')) out.push_back(f);
  if (!line.empty() && line.back() == ',') out.emplace_back();
  return out;
}

double ParseNumber(const std::string& path, int line, const std::string& name, const std::string& text) {
  char* end = nullptr;
  const double v = std::strtod(text.c_str(), &end);
  if (text.empty() || end != text.c_str() + text.size() || !std::isfinite(v))
    throw FileError(path, "line " + std::to_string(line) + ": " + name + " is not a finite number: '" + text + "'");
  return v;
}

std::vector<Candidate> LoadCandidates(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw FileError(path, "cannot open the candidate list");
  std::string line;
  if (!std::getline(in, line)) throw FileError(path, "empty file (expected the header '" + std::string(kHeader) + "')");
  if (!line.empty() && line.back() == '\r') line.pop_back();
  if (line != kHeader) throw FileError(path, "line 1: expected the header '" + std::string(kHeader) + "', got '" + line + "'");
  std::vector<Candidate> out;
  int n = 1;
  while (std::getline(in, line)) {
    ++n;
    if (!line.empty() && line.back() == '\r') line.pop_back();
    if (line.empty()) continue;
    const auto f = SplitCsv(line);
    if (f.size() != 8)
      throw FileError(path, "line " + std::to_string(n) + ": expected 8 fields (" + kHeader + "), got " +
                                std::to_string(f.size()) + ": '" + line + "'");
    Candidate c;
    c.id = f[0];
    c.object = f[1];
    c.rack = f[2];
    c.p_WX = {ParseNumber(path, n, "x", f[3]), ParseNumber(path, n, "y", f[4]), ParseNumber(path, n, "z", f[5])};
    c.yaw_deg = ParseNumber(path, n, "yaw_deg", f[6]);
    c.seed = f[7];
    if (c.id.empty() || c.object.empty() || c.rack.find('/') == std::string::npos)
      throw FileError(path, "line " + std::to_string(n) + ": need an id, an object and a rack as <dishwasher>/<rack>: '" +
                                line + "'");
    out.push_back(c);
  }
  if (out.empty()) throw FileError(path, "no candidates after the header");
  return out;
}

const Rack& FindRack(const std::vector<Dishwasher>& dws, const std::string& name) {
  const auto slash = name.find('/');
  for (const Dishwasher& dw : dws)
    if (dw.name == name.substr(0, slash)) return dw.rack(name.substr(slash + 1));
  throw InvalidInput("unknown dishwasher in rack '" + name + "' (known: dw1, dw2)");
}

std::string Num(double v) { return FormatRoundTrip(v); }

/// CPU time of the calling thread, s: unlike wall time, not inflated by other jobs sharing the cores.
double ThreadCpuSeconds() {
  timespec ts{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return ts.tv_sec + 1e-9 * ts.tv_nsec;
}

std::string PoseCsv(const Eigen::Isometry3d& X) {
  const Eigen::Quaterniond q(X.rotation());
  const Eigen::Vector3d& p = X.translation();
  return Num(p.x()) + ',' + Num(p.y()) + ',' + Num(p.z()) + ',' + Num(q.w()) + ',' + Num(q.x()) + ',' + Num(q.y()) +
         ',' + Num(q.z());
}

int Main(int argc, char** argv) {
  cli::CommandLine cl("peer_validate",
                      "Validates a candidate list with our simulator (one thread) and writes labels, times and start "
                      "poses for the peer comparison.");
  cl.AddString("candidates", "", "candidate CSV (id,object,rack,x,y,z,yaw_deg,seed)");
  cl.AddString("out", "", "output CSV (atomically); a JSON sidecar <out>.json holds the shared parameters");
  cl.AddString("assets", std::string(DISHLOAD_SOURCE_DIR) + "/assets", "assets directory");
  if (!cl.Parse(argc, argv)) return 0;
  if (cl.GetString("candidates").empty() || cl.GetString("out").empty())
    throw cli::UsageError("--candidates and --out are required");
  const std::string assets = cl.GetString("assets");
  const std::vector<Candidate> candidates = LoadCandidates(cl.GetString("candidates"));
  std::map<std::string, ObjectInfo> manifest;
  for (const ObjectInfo& o : LoadManifest(assets + "/objects/manifest.csv")) manifest[o.name] = o;
  const auto dishwashers = MakeDishwashers();
  for (const Candidate& c : candidates) {
    if (!manifest.count(c.object))
      throw InvalidInput("candidate " + c.id + ": unknown object '" + c.object + "' (not in " + assets +
                         "/objects/manifest.csv)");
    FindRack(dishwashers, c.rack);
  }

  const SimConfig sim;  // defaults: the configuration every validation in the library uses
  const ValidatorConfig vc;
  std::map<std::string, std::shared_ptr<const StaticCloud>> clouds;
  std::map<std::string, std::shared_ptr<const RigidShape>> shapes;
  std::map<std::string, double> setup_s;
  std::ostringstream csv, json;
  csv << "id,object,rack,valid,reason,deviation,rotation_deg,translation_m,steps,sim_time_s,wall_s,cpu_s,max_penetration_m,"
         "s0_x,s0_y,s0_z,s0_qw,s0_qx,s0_qy,s0_qz,final_x,final_y,final_z,final_qw,final_qx,final_qy,final_qz\n";
  for (const Candidate& c : candidates) {
    if (!clouds.count(c.rack)) {
      const double t0 = bench::NowSeconds();
      const auto slash = c.rack.find('/');
      clouds[c.rack] = StaticCloud::Create(LoadPointCloud(assets + "/dishwashers/" + c.rack.substr(0, slash) + "/" +
                                                          c.rack.substr(slash + 1) + "_cloud.pcd"));
      setup_s["cloud " + c.rack] = bench::NowSeconds() - t0;
    }
    const ObjectInfo& info = manifest.at(c.object);
    if (!shapes.count(c.object)) {
      const double t0 = bench::NowSeconds();
      shapes[c.object] = RigidShape::Create(LoadMesh(info.mesh_path));
      setup_s["shape " + c.object] = bench::NowSeconds() - t0;
    }
    const PhysicalMaterial material{info.density, info.friction, 0.0};
    const PlacementValidator validator(clouds[c.rack], material, sim, vc);
    const Eigen::Matrix3d R_WM = Eigen::AngleAxisd(c.yaw_deg * M_PI / 180.0, Eigen::Vector3d::UnitZ()).toRotationMatrix() *
                                 CalcSlotFrame(FindRack(dishwashers, c.rack)) * info.q_PO.toRotationMatrix();
    const double t0 = bench::NowSeconds(), c0 = ThreadCpuSeconds();
    const PlacementResult r = validator.Validate({shapes[c.object], material}, c.p_WX, R_WM);
    const double wall = bench::NowSeconds() - t0, cpu = ThreadCpuSeconds() - c0;
    csv << c.id << ',' << c.object << ',' << c.rack << ',' << (r.valid ? 1 : 0) << ',' << ToString(r.reason) << ','
        << Num(r.deviation) << ',' << Num(r.rotation_angle * 180.0 / M_PI) << ',' << Num(r.translation) << ','
        << r.steps << ',' << Num(r.sim_time) << ',' << Num(wall) << ',' << Num(cpu) << ',' << Num(r.max_penetration)
        << ',' << PoseCsv(r.X_WM_start) << ',' << PoseCsv(r.X_WM_final) << '\n';
  }

  // The sidecar: per object its mass properties (as our simulator uses them) and the shared criteria.
  json << "{\n  \"time_step\": " << Num(sim.time_step) << ",\n  \"gravity\": [" << Num(sim.gravity.x()) << ", "
       << Num(sim.gravity.y()) << ", " << Num(sim.gravity.z()) << "],\n  \"friction_rule\": \"max\""
       << ",\n  \"clearance\": " << Num(vc.clearance) << ",\n  \"rest_speed\": " << Num(vc.rest_speed)
       << ",\n  \"rest_energy_delta\": " << Num(vc.rest_energy_delta) << ",\n  \"rest_window\": " << Num(vc.rest_window)
       << ",\n  \"max_time\": " << Num(vc.max_time) << ",\n  \"max_travel\": " << Num(vc.max_travel)
       << ",\n  \"rotation_tolerance\": " << Num(vc.rotation_tolerance)
       << ",\n  \"translation_tolerance\": " << Num(vc.translation_tolerance)
       << ",\n  \"max_start_penetration\": " << Num(vc.max_start_penetration) << ",\n  \"setup_s\": {";
  bool first = true;
  for (const auto& [k, v] : setup_s) {
    json << (first ? "" : ", ") << '"' << k << "\": " << Num(v);
    first = false;
  }
  json << "},\n  \"objects\": {";
  first = true;
  for (const auto& [name, shape] : shapes) {
    const ObjectInfo& info = manifest.at(name);
    const MassProperties& u = shape->unit_mass_properties();
    const Eigen::Matrix3d I = info.density * u.I_Cm_M;
    json << (first ? "\n" : ",\n") << "    \"" << name << "\": {\"mesh\": \"" << info.mesh_path << "\", \"class\": \""
         << ToString(info.item_class) << "\", \"mass\": " << Num(info.density * u.volume) << ", \"friction\": "
         << Num(info.friction) << ", \"p_MBcm\": [" << Num(u.p_MCm.x()) << ", " << Num(u.p_MCm.y()) << ", "
         << Num(u.p_MCm.z()) << "], \"I_Bcm_M\": [" << Num(I(0, 0)) << ", " << Num(I(1, 1)) << ", " << Num(I(2, 2))
         << ", " << Num(I(0, 1)) << ", " << Num(I(0, 2)) << ", " << Num(I(1, 2)) << "], \"bounding_radius\": "
         << Num(shape->bounding_radius()) << ", \"triangles\": " << shape->mesh().triangles.size() << "}";
    first = false;
  }
  json << "\n  }\n}\n";
  WriteFileAtomically(cl.GetString("out"), csv.str());
  WriteFileAtomically(cl.GetString("out") + ".json", json.str());
  std::printf("peer_validate: %zu candidates, wrote %s and %s.json\n", candidates.size(), cl.GetString("out").c_str(),
              cl.GetString("out").c_str());
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  return cli::Run("peer_validate", [&] { return Main(argc, argv); });
}
