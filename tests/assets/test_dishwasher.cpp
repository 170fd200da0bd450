// Dishwasher racks: wire counts per kind as designed, tine rows with the designed counts, spacing, length and
// angles, everything inside the rack's outline, the rack mesh consistent with the wire list, the wire list
// file round-tripping exactly, and the dense cloud lying on the visible wire surfaces.
#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <string>

#include <omp.h>

#include <catch2/catch.hpp>

#include "assets/asset_checks.h"
#include "common/test_util.h"
#include "dishload/assets/dishwasher.h"
#include "dishload/assets/kitchen.h"
#include "dishload/core/error.h"

using dishload::Dishwasher;
using dishload::Rack;
using dishload::TineRow;
using dishload::Wire;
using dishload::WireKind;
using Eigen::Vector3d;

namespace {

constexpr double kDeg = M_PI / 180.0;

std::map<WireKind, int> CountKinds(const Rack& rack) {
  std::map<WireKind, int> n;
  for (const Wire& w : rack.wires) ++n[w.kind];
  return n;
}

// Distance from p to the axis segment of w, and the axial parameter in [0, 1] (unclamped).
double AxisDistance(const Wire& w, const Vector3d& p, double* t) {
  const Vector3d d = w.p_WB - w.p_WA;
  *t = (p - w.p_WA).dot(d) / d.squaredNorm();
  return ((p - w.p_WA) - *t * d).norm();
}

struct RowDesign {
  const char* name;
  int count;
  double spacing, length, tilt_deg, lean_deg, diameter;
};

void CheckRows(const Rack& rack, const std::vector<RowDesign>& design) {
  REQUIRE(rack.rows.size() == design.size());
  for (size_t i = 0; i < design.size(); ++i) {
    const TineRow& row = rack.rows[i];
    const RowDesign& d = design[i];
    CAPTURE(d.name);
    CHECK(row.name == d.name);
    CHECK(row.count == d.count);
    CHECK(row.spacing == Approx(d.spacing).epsilon(1e-12));
    // The wires of this row: one base bar and `count` tines whose feet are `spacing` apart along the row.
    std::vector<const Wire*> tines;
    int bases = 0;
    for (const Wire& w : rack.wires) {
      if (w.row != static_cast<int>(i)) continue;
      if (w.kind == WireKind::kRowBase) ++bases;
      if (w.kind == WireKind::kTine || w.kind == WireKind::kPeg) tines.push_back(&w);
    }
    CHECK(bases == 1);
    REQUIRE(static_cast<int>(tines.size()) == d.count);
    for (int k = 0; k < d.count; ++k) {
      const Wire& w = *tines[k];
      CHECK(w.radius * 2 == Approx(d.diameter).epsilon(1e-12));
      CHECK((w.p_WB - w.p_WA).norm() == Approx(d.length).epsilon(1e-12));
      if (k > 0) CHECK((w.p_WA - tines[k - 1]->p_WA).norm() == Approx(d.spacing).epsilon(1e-12));
      // The axis makes the designed angles: lean along the row, tilt about it.
      const Vector3d a = (w.p_WB - w.p_WA).normalized();
      CHECK(std::asin(a.dot(row.direction)) == Approx(d.lean_deg * kDeg).margin(1e-12));
      CHECK(std::atan2(a.dot(row.direction.cross(Vector3d::UnitZ())), a.z()) == Approx(d.tilt_deg * kDeg).margin(1e-12));
      CHECK(a.z() > 0.8);  // tips up
    }
  }
}

void CheckInsideOutline(const Rack& rack) {
  const double hx = 0.5 * rack.size.x(), hy = 0.5 * rack.size.y();
  for (const Wire& w : rack.wires) {
    for (const Vector3d& p : {w.p_WA, w.p_WB}) {
      const Vector3d q = p - rack.p_WO;
      CHECK(std::abs(q.x()) <= hx + 1e-12);
      CHECK(std::abs(q.y()) <= hy + 1e-12);
      CHECK(q.z() - w.radius >= -1e-12);
      CHECK(q.z() + w.radius <= rack.wall_height + 1e-12);
    }
  }
}

}  // namespace

TEST_CASE("dishwasher: dw1 lower rack as designed", "[assets][dishwasher]") {
  const Dishwasher dw = dishload::MakeDishwasher1();
  REQUIRE(dw.racks.size() == 1);
  const Rack& rack = dw.rack("lower");
  CHECK_THROWS_AS(dw.rack("upper"), dishload::InvalidInput);
  CHECK(rack.size.x() == 0.55);
  CHECK(rack.size.y() == 0.50);
  // Frame 4; floor 9 cross wires (5 cm) + 21 long wires (2.5 cm); 42 posts + 4 rail; rim 4; 4 rows.
  const auto n = CountKinds(rack);
  CHECK(n.at(WireKind::kFrame) == 4);
  CHECK(n.at(WireKind::kFloor) == 9 + 21);
  CHECK(n.at(WireKind::kWall) == 42 + 4);
  CHECK(n.at(WireKind::kRim) == 4);
  CHECK(n.at(WireKind::kRowBase) == 4);
  CHECK(n.at(WireKind::kTine) == 44);
  CHECK(rack.wires.size() == 132u);
  CheckRows(rack, {{"left_outer", 11, 0.038, 0.125, 0, 0, 0.0035},
                   {"left_inner", 11, 0.038, 0.125, 0, 0, 0.0035},
                   {"right_inner", 11, 0.038, 0.125, 0, 0, 0.0035},
                   {"right_outer", 11, 0.038, 0.125, 0, 0, 0.0035}});
  CheckInsideOutline(rack);
  CHECK(rack.floor_top_z == Approx(0.0025 + 0.003 - 0.0005 + 0.0015).epsilon(1e-12));
  // The two rows of a section are 10 cm apart: a 27 cm plate standing across them has its lower edge
  // below 1 cm between the rows and is held over the tines' 12.5 cm.
  CHECK(rack.rows[1].p_WS.x() - rack.rows[0].p_WS.x() == Approx(0.10));
}

TEST_CASE("dishwasher: dw2 lower and upper racks as designed", "[assets][dishwasher]") {
  const Dishwasher dw = dishload::MakeDishwasher2();
  REQUIRE(dw.racks.size() == 2);
  const Rack& lower = dw.rack("lower");
  const auto n = CountKinds(lower);
  CHECK(n.at(WireKind::kFrame) == 4);
  CHECK(n.at(WireKind::kFloor) == 13 + 27);   // 4 cm and 2 cm pitch
  CHECK(n.at(WireKind::kWall) == 2 * 14 + 2 * 11 + 2 * 4);  // posts every <= 4.5 cm, two rails
  CHECK(n.at(WireKind::kTine) == 2 * 10 + 2 * 13);
  CheckRows(lower, {{"fixed_outer", 10, 0.042, 0.14, 0, 15, 0.0035},
                    {"fixed_inner", 10, 0.042, 0.14, 0, 15, 0.0035},
                    {"fold_inner", 13, 0.032, 0.115, -5, 0, 0.003},
                    {"fold_outer", 13, 0.032, 0.115, 5, 0, 0.003}});
  CHECK(lower.rows[2].fold_down);
  CHECK_FALSE(lower.rows[0].fold_down);
  CheckInsideOutline(lower);

  const Rack& upper = dw.rack("upper");
  CHECK(CountKinds(upper).at(WireKind::kPeg) == 6 + 8 + 8 + 9);
  CHECK(CountKinds(upper).count(WireKind::kTine) == 0);
  CheckRows(upper, {{"glasses", 6, 0.075, 0.085, 0, 0, 0.003},
                    {"cups_left", 8, 0.055, 0.06, -20, 0, 0.003},
                    {"cups_right", 8, 0.055, 0.06, 20, 0, 0.003},
                    {"bowls", 9, 0.045, 0.07, 25, 0, 0.003}});
  CheckInsideOutline(upper);
  // The upper rack's underside clears the lower rack's tallest tine tip by more than a dinner plate's
  // radius above the tine tips' height would need: 27 cm plates stand in the lower rack.
  double top = 0.0;
  for (const Wire& w : lower.wires) top = std::max({top, w.p_WA.z(), w.p_WB.z()});
  CHECK(upper.p_WO.z() - top > 0.15);
  CHECK(upper.p_WO.z() > 0.27 + lower.floor_top_z);
}

TEST_CASE("dishwasher: rack mesh is the union of the wires' closed cylinders", "[assets][dishwasher]") {
  for (const Dishwasher& dw : dishload::MakeDishwashers()) {
    for (const Rack& rack : dw.racks) {
      CAPTURE(dw.name, rack.name);
      const dishload::TriangleMesh mesh = dishload::MakeRackMesh(rack);
      CHECK(mesh.num_triangles() == 48 * static_cast<int>(rack.wires.size()));
      CHECK(dishload::test::IsClosedOriented(mesh));
      // Volume: each 12-sided prism has area 3 r^2 (inscribed dodecagon).
      double v = 0.0;
      for (const Wire& w : rack.wires) v += 3.0 * w.radius * w.radius * (w.p_WB - w.p_WA).norm();
      CHECK(dishload::test::SignedVolume(mesh) == Approx(v).epsilon(1e-9));
      // Every vertex lies on the surface of its wire.
      for (size_t i = 0; i < rack.wires.size(); ++i) {
        const Wire& w = rack.wires[i];
        for (int k = 0; k < 26; ++k) {
          double t;
          const double d = AxisDistance(w, mesh.vertices[26 * i + k], &t);
          CHECK((d < 1e-12 || std::abs(d - w.radius) < 1e-12));
        }
      }
    }
  }
}

TEST_CASE("dishwasher: wire list files round-trip exactly", "[assets][dishwasher]") {
  const Rack rack = dishload::MakeDishwasher2().rack("upper");
  const std::string path = dishload::test::ScratchDir() + "/upper_wires.csv";
  dishload::SaveWires(path, rack);
  const std::vector<Wire> back = dishload::LoadWires(path);
  REQUIRE(back.size() == rack.wires.size());
  for (size_t i = 0; i < back.size(); ++i) {
    CHECK((back[i].p_WA.array() == rack.wires[i].p_WA.array()).all());
    CHECK((back[i].p_WB.array() == rack.wires[i].p_WB.array()).all());
    CHECK(back[i].radius == rack.wires[i].radius);
    CHECK(back[i].kind == rack.wires[i].kind);
    CHECK(back[i].row == rack.wires[i].row);
  }
  // Bad input names the file and the line.
  const std::string bad = dishload::test::ScratchDir() + "/bad_wires.csv";
  {
    std::ofstream f(bad);
    f << "# header\n0 0 0 1 1 1 0.002\n0 0 0 1 1 x 0.002\n";
  }
  try {
    dishload::LoadWires(bad);
    FAIL("no throw");
  } catch (const dishload::FileError& e) {
    CHECK(e.path() == bad);
    CHECK(std::string(e.what()).find("line 3") != std::string::npos);
  }
  CHECK_THROWS_AS(dishload::LoadWires(bad + ".missing"), dishload::FileError);
}

TEST_CASE("dishwasher: rack cloud lies on the visible wire surfaces, deterministically", "[assets][dishwasher]") {
  const Rack rack = dishload::MakeDishwasher1().rack("lower");
  const int n = dishload::test::TestCount(20000);
  const dishload::PointCloud cloud = dishload::SampleRackCloud(rack, n, dishload::test::TestSeed());
  REQUIRE(cloud.size() == n);
  REQUIRE(cloud.has_normals());
  const double inscribed = std::cos(M_PI / 12);
  int off_surface = 0, hidden = 0, bad_normal = 0, on_tines = 0;
  for (int i = 0; i < cloud.size(); ++i) {
    const Vector3d& p = cloud.points[i];
    bool on_some = false, normal_ok = false, on_tine = false;
    for (const Wire& w : rack.wires) {
      double t;
      const double d = AxisDistance(w, p, &t);
      if (t < 0.0 || t > 1.0) continue;
      if (d >= inscribed * w.radius - 1e-9 && d <= w.radius + 1e-9) {
        on_some = true;
        const Vector3d axis = (w.p_WB - w.p_WA).normalized();
        const Vector3d radial = ((p - w.p_WA) - (p - w.p_WA).dot(axis) * axis).normalized();
        // Faceted: the face normal is within half a facet angle of the true radial direction.
        if (cloud.normals[i].dot(radial) >= std::cos(M_PI / 12) - 1e-9) {
          normal_ok = true;
          on_tine = on_tine || w.kind == WireKind::kTine;
        }
      } else if (d < inscribed * w.radius * (1.0 - 1e-6)) {
        ++hidden;
      }
    }
    if (!on_some) ++off_surface;
    if (on_some && !normal_ok) ++bad_normal;
    if (on_tine) ++on_tines;
  }
  CHECK(off_surface == 0);
  CHECK(hidden == 0);
  CHECK(bad_normal == 0);
  // Tines carry their share of the area: 44 x 12.5 cm x 2 pi 1.75 mm of ~ 0.37 m^2 in all.
  CHECK(on_tines > n / 20);

  const dishload::PointCloud again = dishload::SampleRackCloud(rack, n, dishload::test::TestSeed());
  const int threads = omp_get_max_threads();
  omp_set_num_threads(1);
  const dishload::PointCloud serial = dishload::SampleRackCloud(rack, n, dishload::test::TestSeed());
  omp_set_num_threads(threads);
  bool same = true;
  for (int i = 0; i < n; ++i) {
    same = same && (again.points[i].array() == cloud.points[i].array()).all() &&
           (serial.points[i].array() == cloud.points[i].array()).all();
  }
  CHECK(same);
  CHECK_THROWS_AS(dishload::SampleRackCloud(rack, 0, 1), dishload::InvalidInput);
}

TEST_CASE("dishwasher: dump wire lists", "[.][wires]") {
  for (const Dishwasher& dw : dishload::MakeDishwashers()) {
    for (const Rack& rack : dw.racks) dishload::SaveWires(dishload::test::ScratchDir() + "/" + dw.name + "_" + rack.name + ".csv", rack);
  }
}

TEST_CASE("dishwasher: plates and saucers fit the lower racks' slots", "[assets][dishwasher]") {
  // A plate stands on its rim between two neighbouring tines: the clear gap (spacing minus one wire
  // diameter) must exceed the plate's overall height (its extent along the row once placed), and the
  // plate must clear the upper rack.
  for (const Dishwasher& dw : dishload::MakeDishwashers()) {
    const Rack& lower = dw.rack("lower");
    for (const std::string& name : dishload::KitchenItemNames()) {
      const dishload::KitchenItem item = dishload::MakeKitchenItem(name);
      if (item.item_class != dishload::ItemClass::kPlate && item.item_class != dishload::ItemClass::kSaucer) continue;
      CAPTURE(dw.name, name);
      Vector3d lo, hi;
      item.mesh.CalcBounds(&lo, &hi);
      for (const TineRow& row : lower.rows) CHECK(row.spacing - 2.0 * row.radius > hi.z() + 0.005);
      if (dw.racks.size() > 1) CHECK(dw.rack("upper").p_WO.z() > lower.floor_top_z + (hi.x() - lo.x()) + 0.02);
    }
  }
}

TEST_CASE("dishwasher: the slot frame of every rack is a right-handed rotation along its first row", "[assets][dishwasher]") {
  for (const dishload::Dishwasher& dw : dishload::MakeDishwashers()) {
    for (const dishload::Rack& rack : dw.racks) {
      INFO(dw.name << " " << rack.name);
      const Eigen::Matrix3d R_WP = dishload::CalcSlotFrame(rack);
      CHECK((R_WP.transpose() * R_WP - Eigen::Matrix3d::Identity()).norm() < 1e-12);
      CHECK(R_WP.determinant() > 0.0);
      CHECK(R_WP.col(2).isApprox(Eigen::Vector3d::UnitZ()));
      REQUIRE_FALSE(rack.rows.empty());
      // x is the first row's direction (horizontal for every bundled rack), so the frame's x axis is the row.
      CHECK(R_WP.col(0).dot(rack.rows[0].direction.normalized()) > 1.0 - 1e-12);
    }
  }
  // A rack with no rows has the identity.
  dishload::Rack bare = dishload::MakeDishwasher1().racks.at(0);
  bare.rows.clear();
  CHECK(dishload::CalcSlotFrame(bare) == Eigen::Matrix3d::Identity());
}
