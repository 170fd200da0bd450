// Kitchen items: closed, outward, thin-walled solids with the dimensions of the brief (a table of named
// cases with stated tolerances), plausible masses, valid profiles, and mug handles embedded in the wall.
#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include <catch2/catch.hpp>

#include "assets/asset_checks.h"
#include "common/test_util.h"
#include "dishload/assets/kitchen.h"
#include "dishload/core/error.h"
#include "dishload/geometry/mass_properties.h"
#include "dishload/geometry/mesh_check.h"

using dishload::ItemClass;
using dishload::KitchenItem;
using Eigen::Vector2d;
using Eigen::Vector3d;

namespace {

struct Spec {
  const char* name;
  ItemClass cls;
  double diameter;   // m, outer diameter of the body (handle excluded)
  double height;     // m, overall
  double thickness;  // m, nominal wall (0: not a uniform shell, not checked)
  double mass_lo, mass_hi;  // kg, plausible range for such an item in porcelain or glass
};

// The brief's targets. Diameters within 1.5 mm, heights within 3 mm: the designs aim at the nominal values
// and only the lip rounding and foot rings move them.
const std::vector<Spec>& Specs() {
  static const std::vector<Spec> specs{
      {"dinner_plate", ItemClass::kPlate, 0.270, 0.023, 0.0030, 0.35, 0.75},
      {"dinner_plate_coupe", ItemClass::kPlate, 0.260, 0.017, 0.0026, 0.30, 0.70},
      {"salad_plate", ItemClass::kPlate, 0.210, 0.020, 0.0028, 0.20, 0.45},
      {"saucer", ItemClass::kSaucer, 0.150, 0.021, 0.0030, 0.08, 0.25},
      {"soup_bowl", ItemClass::kBowl, 0.200, 0.052, 0.0035, 0.25, 0.60},
      {"cereal_bowl", ItemClass::kBowl, 0.150, 0.066, 0.0035, 0.18, 0.45},
      {"cereal_bowl_conical", ItemClass::kBowl, 0.160, 0.073, 0.0040, 0.20, 0.55},
      {"mug", ItemClass::kMug, 0.080, 0.095, 0.0, 0.22, 0.45},
      {"mug_tapered", ItemClass::kMug, 0.086, 0.105, 0.0, 0.20, 0.45},
      {"wine_glass", ItemClass::kGlass, 0.084, 0.190, 0.0, 0.08, 0.25},
      {"tumbler", ItemClass::kTumbler, 0.075, 0.100, 0.0, 0.15, 0.40},
  };
  return specs;
}

bool SegmentsCross(const Vector2d& a, const Vector2d& b, const Vector2d& c, const Vector2d& d) {
  auto orient = [](const Vector2d& p, const Vector2d& q, const Vector2d& r) {
    return (q - p).x() * (r - p).y() - (q - p).y() * (r - p).x();
  };
  const double o1 = orient(a, b, c), o2 = orient(a, b, d), o3 = orient(c, d, a), o4 = orient(c, d, b);
  return ((o1 > 0) != (o2 > 0)) && ((o3 > 0) != (o4 > 0)) && o1 != 0 && o2 != 0 && o3 != 0 && o4 != 0;
}

bool InsidePolygon(const std::vector<Vector2d>& poly, const Vector2d& p) {
  bool inside = false;
  for (size_t i = 0, j = poly.size() - 1; i < poly.size(); j = i++) {
    if ((poly[i].y() > p.y()) != (poly[j].y() > p.y())) {
      const double x = poly[i].x() + (p.y() - poly[i].y()) / (poly[j].y() - poly[i].y()) * (poly[j].x() - poly[i].x());
      if (p.x() < x) inside = !inside;
    }
  }
  return inside;
}

// Largest radius at which the horizontal line at z meets the profile: the outer surface.
double OuterRadiusAt(const std::vector<Vector2d>& poly, double z) {
  double r = 0.0;
  for (size_t i = 0, j = poly.size() - 1; i < poly.size(); j = i++) {
    if ((poly[i].y() > z) != (poly[j].y() > z)) {
      r = std::max(r, poly[i].x() + (z - poly[i].y()) / (poly[j].y() - poly[i].y()) * (poly[j].x() - poly[i].x()));
    }
  }
  return r;
}

}  // namespace

TEST_CASE("kitchen: the item list matches the spec table", "[assets][kitchen]") {
  const std::vector<std::string> names = dishload::KitchenItemNames();
  REQUIRE(names.size() == Specs().size());
  for (size_t i = 0; i < names.size(); ++i) CHECK(names[i] == Specs()[i].name);
  CHECK_THROWS_AS(dishload::MakeKitchenItem("teapot"), dishload::InvalidInput);
}

TEST_CASE("kitchen: every item is closed, outward, to size and of plausible mass", "[assets][kitchen]") {
  for (const Spec& spec : Specs()) {
    CAPTURE(spec.name);
    const KitchenItem item = dishload::MakeKitchenItem(spec.name);
    CHECK(item.name == spec.name);
    CHECK(item.item_class == spec.cls);
    REQUIRE(!item.components.empty());
    CHECK(item.components.size() == (spec.cls == ItemClass::kMug ? 2u : 1u));
    double volume = 0.0;
    for (const auto& c : item.components) {
      CHECK(dishload::test::IsClosedOriented(c));
      const dishload::MeshReport report = dishload::CheckMesh(c);
      CHECK(report.is_watertight());
      CHECK(report.degenerate_triangles.empty());
      CHECK(report.num_components == 1);
      CHECK(dishload::test::SignedVolume(c) > 0.0);
      const dishload::MassProperties mp = dishload::CalcMassProperties(c, item.material.density);
      CHECK(std::string(mp.method) == "exact");
      CHECK(mp.volume == Approx(dishload::test::SignedVolume(c)).epsilon(1e-9));
      volume += mp.volume;
    }
    // The whole mesh: closed shells, one per component (the mug's handle overlaps the wall, unwelded).
    CHECK(dishload::CheckMesh(item.mesh).is_watertight());
    CHECK(dishload::CheckMesh(item.mesh).num_components == static_cast<int>(item.components.size()));
    CHECK(dishload::test::SignedVolume(item.mesh) == Approx(volume).epsilon(1e-12));
    // Moderate but smooth: a few thousand triangles.
    CHECK(item.mesh.num_triangles() >= 1500);
    CHECK(item.mesh.num_triangles() <= 10000);

    Vector3d lo, hi;
    item.components[0].CalcBounds(&lo, &hi);
    const double diameter = std::max(hi.x() - lo.x(), hi.y() - lo.y());
    item.mesh.CalcBounds(&lo, &hi);
    CHECK(std::abs(diameter - spec.diameter) < 0.0015);
    CHECK(std::abs(hi.z() - spec.height) < 0.003);
    CHECK(lo.z() == 0.0);  // origin at the base: the lowest point is on z = 0
    CHECK(std::abs(item.nominal_diameter - spec.diameter) < 1e-12);

    const double mass = item.material.density * (volume - item.overlap_volume);
    CHECK(mass > spec.mass_lo);
    CHECK(mass < spec.mass_hi);
    if (spec.thickness > 0.0) {
      // A thin shell of thickness t has volume ~ area * t / 2 (both faces counted in the area); the foot
      // ring and lip add a little.
      const double t_eff = 2.0 * volume / item.mesh.CalcArea();
      CHECK(t_eff > 0.9 * spec.thickness);
      CHECK(t_eff < 1.2 * spec.thickness);
    }
  }
}

TEST_CASE("kitchen: profiles are simple, counter-clockwise, with poles on the axis", "[assets][kitchen]") {
  for (const std::string& name : dishload::KitchenItemNames()) {
    CAPTURE(name);
    const std::vector<Vector2d> p = dishload::MakeKitchenItem(name).profile;
    const size_t n = p.size();
    REQUIRE(n >= 8);
    CHECK(p.front().x() == 0.0);
    CHECK(p.back().x() == 0.0);
    double area2 = 0.0;
    for (size_t i = 0; i < n; ++i) area2 += p[i].x() * p[(i + 1) % n].y() - p[(i + 1) % n].x() * p[i].y();
    CHECK(area2 > 0.0);
    int crossings = 0;
    for (size_t i = 0; i < n; ++i) {
      for (size_t j = i + 2; j < n; ++j) {
        if (i == 0 && j == n - 1) continue;  // adjacent through the closing edge
        if (SegmentsCross(p[i], p[i + 1], p[j], p[(j + 1) % n])) ++crossings;
      }
    }
    CHECK(crossings == 0);
    for (size_t i = 1; i + 1 < n; ++i) CHECK(p[i].x() > 1e-4);
  }
}

TEST_CASE("kitchen: mug handles are embedded in the wall and stay out of the cup", "[assets][kitchen]") {
  for (const char* name : {"mug", "mug_tapered"}) {
    CAPTURE(name);
    const KitchenItem mug = dishload::MakeKitchenItem(name);
    REQUIRE(mug.handle_path.size() >= 3);
    // Both ends of the centre line lie inside the wall's cross-section.
    for (const Vector3d& end : {mug.handle_path.front(), mug.handle_path.back()}) {
      CHECK(InsidePolygon(mug.profile, Vector2d(std::hypot(end.x(), end.y()), end.z())));
    }
    // The handle's mid point is well outside the wall: it is a handle, not a bump.
    const Vector3d mid = mug.handle_path[mug.handle_path.size() / 2];
    CHECK(mid.x() - OuterRadiusAt(mug.profile, mid.z()) > 0.015);
    // No handle vertex is in the cavity: each is either in the wall or outside the outer surface.
    int in_cavity = 0;
    for (const Vector3d& v : mug.components[1].vertices) {
      const Vector2d rz(std::hypot(v.x(), v.y()), v.z());
      if (!InsidePolygon(mug.profile, rz) && rz.x() < OuterRadiusAt(mug.profile, rz.y())) ++in_cavity;
    }
    CHECK(in_cavity == 0);
    // The overlap is the two embedded stubs: positive, below a cm^3.
    CHECK(mug.overlap_volume > 0.0);
    CHECK(mug.overlap_volume < 1e-6);
  }
}

TEST_CASE("kitchen: generation is deterministic bit for bit", "[assets][kitchen]") {
  for (const std::string& name : dishload::KitchenItemNames()) {
    CAPTURE(name);
    const KitchenItem a = dishload::MakeKitchenItem(name), b = dishload::MakeKitchenItem(name);
    REQUIRE(a.mesh.num_vertices() == b.mesh.num_vertices());
    REQUIRE(a.mesh.triangles == b.mesh.triangles);
    bool same = true;
    for (int i = 0; i < a.mesh.num_vertices(); ++i) same = same && (a.mesh.vertices[i].array() == b.mesh.vertices[i].array()).all();
    CHECK(same);
  }
}

TEST_CASE("kitchen: placing rotations per class", "[assets][kitchen]") {
  const Eigen::Matrix3d R_plate = dishload::CalcPlacingRotation(ItemClass::kPlate).toRotationMatrix();
  CHECK((R_plate * Vector3d::UnitZ() - Vector3d::UnitX()).norm() < 1e-12);  // axis along the row
  CHECK(R_plate.determinant() == Approx(1.0));
  for (ItemClass c : {ItemClass::kBowl, ItemClass::kMug, ItemClass::kGlass, ItemClass::kTumbler}) {
    const Eigen::Matrix3d R = dishload::CalcPlacingRotation(c).toRotationMatrix();
    CHECK((R * Vector3d::UnitZ() + Vector3d::UnitZ()).norm() < 1e-12);  // mouth down
    CHECK(R.determinant() == Approx(1.0));
  }
  CHECK(dishload::ParseItemClass("tumbler") == ItemClass::kTumbler);
  CHECK_THROWS_AS(dishload::ParseItemClass("jug"), dishload::InvalidInput);
}

TEST_CASE("kitchen: print statistics", "[.][stats]") {
  for (const std::string& name : dishload::KitchenItemNames()) {
    const KitchenItem item = dishload::MakeKitchenItem(name);
    Vector3d lo, hi, blo, bhi;
    item.mesh.CalcBounds(&lo, &hi);
    item.components[0].CalcBounds(&blo, &bhi);
    const double v = dishload::test::SignedVolume(item.mesh);
    std::printf("%-20s prof %3zu tris %5d  D %.4f  H %.4f  V %.3e  m %.3f kg  teff %.2f mm  overlap %.2e\n", name.c_str(),
                item.profile.size(), item.mesh.num_triangles(), bhi.x() - blo.x(), hi.z(), v,
                item.material.density * (v - item.overlap_volume), 2e3 * v / item.mesh.CalcArea(), item.overlap_volume);
  }
}

TEST_CASE("kitchen: dump profiles", "[.][profiles]") {
  std::FILE* f = std::fopen((dishload::test::ScratchDir() + "/profiles.txt").c_str(), "w");
  for (const std::string& name : dishload::KitchenItemNames()) {
    const KitchenItem item = dishload::MakeKitchenItem(name);
    std::fprintf(f, "item %s\n", name.c_str());
    for (const Vector2d& p : item.profile) std::fprintf(f, "%.6f %.6f\n", p.x(), p.y());
    for (const Vector3d& p : item.handle_path) std::fprintf(f, "h %.6f %.6f\n", p.x(), p.z());
  }
  std::fclose(f);
}
