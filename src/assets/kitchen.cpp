#include "dishload/assets/kitchen.h"

#include <algorithm>
#include <cmath>
#include <functional>
#include <utility>

#include "dishload/core/error.h"
#include "dishload/core/random.h"
#include "dishload/geometry/primitives.h"

namespace dishload {

// ---------------------------------------------------------------------------------------------------------
// Classes, materials, placing orientation
// ---------------------------------------------------------------------------------------------------------

const char* ToString(ItemClass c) {
  switch (c) {
    case ItemClass::kPlate: return "plate";
    case ItemClass::kSaucer: return "saucer";
    case ItemClass::kBowl: return "bowl";
    case ItemClass::kMug: return "mug";
    case ItemClass::kGlass: return "glass";
    case ItemClass::kTumbler: return "tumbler";
  }
  return "?";
}

ItemClass ParseItemClass(const std::string& name) {
  for (ItemClass c : {ItemClass::kPlate, ItemClass::kSaucer, ItemClass::kBowl, ItemClass::kMug, ItemClass::kGlass,
                      ItemClass::kTumbler}) {
    if (name == ToString(c)) return c;
  }
  DISHLOAD_THROW_UNLESS(false, "unknown item class '" << name
                                                      << "' (known: plate, saucer, bowl, mug, glass, tumbler)");
  return ItemClass::kPlate;
}

Eigen::Quaterniond CalcPlacingRotation(ItemClass c) {
  switch (c) {
    case ItemClass::kPlate:
    case ItemClass::kSaucer:
      return Eigen::Quaterniond(std::sqrt(0.5), 0.0, std::sqrt(0.5), 0.0);  // Ry(90 deg), exact
    case ItemClass::kBowl:
    case ItemClass::kMug:
    case ItemClass::kGlass:
    case ItemClass::kTumbler:
      return Eigen::Quaterniond(0.0, 1.0, 0.0, 0.0);  // Rx(180 deg), exact
  }
  return Eigen::Quaterniond::Identity();
}

Material Porcelain() { return {"porcelain", 2400.0, 0.4}; }
Material Glass() { return {"glass", 2500.0, 0.35}; }

namespace {

// ---------------------------------------------------------------------------------------------------------
// Profile construction in the (r, z) half plane
// ---------------------------------------------------------------------------------------------------------

using Vec2 = Eigen::Vector2d;
using Curve = std::vector<Vec2>;

constexpr double kDenseStep = 2e-4;  // m, sampling of the dense curves before simplification

Vec2 Left(const Vec2& v) { return {-v.y(), v.x()}; }
double Cross(const Vec2& a, const Vec2& b) { return a.x() * b.y() - a.y() * b.x(); }

double SmoothStep(double e0, double e1, double x) {
  const double t = std::clamp((x - e0) / (e1 - e0), 0.0, 1.0);
  return t * t * (3.0 - 2.0 * t);
}

// Appends the points of segment (back of c) -> b every kDenseStep, b included.
void AppendSegment(Curve* c, const Vec2& b) {
  const Vec2 a = c->back();
  const double len = (b - a).norm();
  if (len < 1e-12) return;
  const int n = std::max(1, static_cast<int>(std::ceil(len / kDenseStep)));
  for (int k = 1; k <= n; ++k) c->push_back(a + (b - a) * (static_cast<double>(k) / n));
}

// A polyline through `pts` whose interior corners are rounded with circular fillets of radius fillet[i]
// (clamped so that a fillet uses at most half of each adjacent segment), sampled densely.
Curve RoundedPolyline(const std::vector<Vec2>& pts, const std::vector<double>& fillet) {
  const int n = static_cast<int>(pts.size());
  Curve c{pts[0]};
  for (int i = 1; i + 1 < n; ++i) {
    const Vec2 in = pts[i] - pts[i - 1], out = pts[i + 1] - pts[i];
    const Vec2 d_in = in.normalized(), d_out = out.normalized();
    const double theta = std::atan2(Cross(d_in, d_out), d_in.dot(d_out));
    if (std::abs(theta) < 1e-9 || fillet[i] <= 0.0) {
      AppendSegment(&c, pts[i]);
      continue;
    }
    double rho = fillet[i];
    double tangent = rho * std::tan(0.5 * std::abs(theta));
    const double max_tangent = 0.5 * std::min(in.norm(), out.norm());
    if (tangent > max_tangent) {
      tangent = max_tangent;
      rho = tangent / std::tan(0.5 * std::abs(theta));
    }
    const Vec2 t1 = pts[i] - d_in * tangent;
    const Vec2 centre = t1 + (theta > 0 ? 1.0 : -1.0) * rho * Left(d_in);
    AppendSegment(&c, t1);
    const double a0 = std::atan2(t1.y() - centre.y(), t1.x() - centre.x());
    const int steps = std::max({2, static_cast<int>(std::ceil(std::abs(theta) * rho / kDenseStep)),
                                static_cast<int>(std::ceil(std::abs(theta) / (M_PI / 90.0)))});
    for (int k = 1; k <= steps; ++k) {
      const double a = a0 + theta * k / steps;
      c.push_back(centre + rho * Vec2(std::cos(a), std::sin(a)));
    }
  }
  AppendSegment(&c, pts[n - 1]);
  return c;
}

// Douglas-Peucker on an open polyline: indices of the kept points (first and last always kept), every
// dropped point within `tol` of the chord that replaces it; then chords longer than `max_len` are split at
// dense points.
std::vector<int> Simplify(const Curve& c, double tol, double max_len) {
  const int n = static_cast<int>(c.size());
  std::vector<char> keep(n, 0);
  keep[0] = keep[n - 1] = 1;
  std::vector<std::pair<int, int>> stack{{0, n - 1}};
  while (!stack.empty()) {
    const auto [a, b] = stack.back();
    stack.pop_back();
    if (b - a < 2) continue;
    const Vec2 d = c[b] - c[a];
    const double len = d.norm();
    double worst = -1.0;
    int worst_i = -1;
    for (int i = a + 1; i < b; ++i) {
      const double dist = len > 0 ? std::abs(Cross(d, c[i] - c[a])) / len : (c[i] - c[a]).norm();
      if (dist > worst) {
        worst = dist;
        worst_i = i;
      }
    }
    if (worst > tol) {
      keep[worst_i] = 1;
      stack.push_back({a, worst_i});
      stack.push_back({worst_i, b});
    }
  }
  std::vector<double> s(n, 0.0);
  for (int i = 1; i < n; ++i) s[i] = s[i - 1] + (c[i] - c[i - 1]).norm();
  std::vector<int> out;
  int prev = 0;
  out.push_back(0);
  for (int i = 1; i < n; ++i) {
    if (!keep[i]) continue;
    const double span = s[i] - s[prev];
    const int pieces = static_cast<int>(std::ceil(span / max_len));
    for (int k = 1; k < pieces; ++k) {
      const double target = s[prev] + span * k / pieces;
      int j = prev + 1;
      while (j < i && s[j] < target) ++j;
      if (j < i && j > out.back()) out.push_back(j);
    }
    out.push_back(i);
    prev = i;
  }
  return out;
}

// A thin-walled solid of revolution around a midsurface curve.
struct ShellSpec {
  Curve mid;  ///< dense midsurface from the axis (tangent +r there) to the rim
  std::function<double(double s, const Vec2& c)> thickness;  ///< wall thickness at arclength s, m
  std::function<double(double r)> foot;                      ///< extra offset of the lower side only, m
  Curve lower_prefix;      ///< optional: replaces the lower side for r < prefix_cut (starts on the axis)
  double prefix_cut{0.0};
  double tolerance{1e-4};  ///< m, chord deviation allowed when simplifying the profile
  double max_segment{0.012};
};

// The closed CCW profile: lower side out to the rim, a semicircular lip, upper side back to the axis;
// shifted so that its lowest point is at z = 0 (by *z_shift, subtracted from every z).
Curve BuildShellProfile(const ShellSpec& spec, double* z_shift) {
  const Curve& m = spec.mid;
  const int n = static_cast<int>(m.size());
  Curve lower(n), upper(n);
  double s = 0.0;
  for (int j = 0; j < n; ++j) {
    if (j > 0) s += (m[j] - m[j - 1]).norm();
    const Vec2 t = (m[std::min(j + 1, n - 1)] - m[std::max(j - 1, 0)]).normalized();
    const Vec2 nrm = Left(t);
    const double h = 0.5 * spec.thickness(s, m[j]);
    const double f = spec.foot ? spec.foot(m[j].x()) : 0.0;
    lower[j] = m[j] - nrm * (h + f);
    upper[j] = m[j] + nrm * h;
  }
  lower[0].x() = 0.0;
  upper[0].x() = 0.0;
  Curve dense;
  if (spec.lower_prefix.empty()) {
    dense = lower;
  } else {
    dense = spec.lower_prefix;
    int j = 0;
    while (j < n && lower[j].x() <= spec.prefix_cut) ++j;
    dense.insert(dense.end(), lower.begin() + j, lower.end());
  }
  // Lip: semicircle about the last midsurface point, from the lower side round the tip to the upper side.
  const Vec2 t_end = (m[n - 1] - m[n - 2]).normalized();
  const Vec2 n_end = Left(t_end);
  const double h_end = 0.5 * (upper[n - 1] - lower[n - 1]).dot(n_end);
  constexpr int kLipSteps = 48;
  for (int k = 1; k < kLipSteps; ++k) {
    const double phi = M_PI * k / kLipSteps;
    dense.push_back(m[n - 1] + h_end * (-std::cos(phi) * n_end + std::sin(phi) * t_end));
  }
  for (int j = n - 1; j >= 0; --j) dense.push_back(upper[j]);

  Curve profile;
  for (int i : Simplify(dense, spec.tolerance, spec.max_segment)) profile.push_back(dense[i]);
  double z_min = profile[0].y();
  for (const Vec2& p : profile) z_min = std::min(z_min, p.y());
  for (Vec2& p : profile) p.y() -= z_min;
  *z_shift = z_min;
  return profile;
}

// A foot ring: a flat-bottomed bump of height h, flat width `plateau`, cosine ramps of width `ramp`, centred
// on radius r0.
std::function<double(double)> FootRing(double r0, double h, double plateau, double ramp) {
  return [=](double r) {
    const double x = std::abs(r - r0) - 0.5 * plateau;
    if (x <= 0.0) return h;
    if (x >= ramp) return 0.0;
    return h * 0.5 * (1.0 + std::cos(M_PI * x / ramp));
  };
}

std::function<double(double, const Vec2&)> Constant(double t) {
  return [t](double, const Vec2&) { return t; };
}

// Thickness t0 up to arclength s0, t1 from s1 on, smooth in between.
std::function<double(double, const Vec2&)> Blend(double t0, double s0, double t1, double s1) {
  return [=](double s, const Vec2&) { return t0 + (t1 - t0) * SmoothStep(s0, s1, s); };
}

// Crossing-number point-in-polygon for the (r, z) profile.
bool InsideProfile(const Curve& poly, const Vec2& p) {
  bool inside = false;
  const int n = static_cast<int>(poly.size());
  for (int i = 0, j = n - 1; i < n; j = i++) {
    const Vec2& a = poly[i];
    const Vec2& b = poly[j];
    if ((a.y() > p.y()) != (b.y() > p.y())) {
      const double x = a.x() + (p.y() - a.y()) / (b.y() - a.y()) * (b.x() - a.x());
      if (p.x() < x) inside = !inside;
    }
  }
  return inside;
}

// Radius of the profile's midsurface at height z, on the straight wall of a mug (linear in z).
double LerpRadius(const Vec2& a, const Vec2& b, double z) {
  return a.x() + (b.x() - a.x()) * (z - a.y()) / (b.y() - a.y());
}

// The handle's centre line in the x-z plane: a radial stub out of the wall at z_top, a half ellipse
// (semi-axes a in x, b in z) and a radial stub back into the wall at z_bottom.
std::vector<Eigen::Vector3d> HandlePath(double x_top, double x_bottom, double x_curve, double z_top,
                                        double z_bottom, double a) {
  const double zc = 0.5 * (z_top + z_bottom), b = 0.5 * (z_top - z_bottom);
  std::vector<Eigen::Vector3d> path{{x_top, 0.0, z_top}};
  constexpr int kSteps = 28;
  for (int k = 0; k <= kSteps; ++k) {
    const double th = 0.5 * M_PI - M_PI * k / kSteps;
    path.emplace_back(x_curve + a * std::cos(th), 0.0, zc + b * std::sin(th));
  }
  path.emplace_back(x_bottom, 0.0, z_bottom);
  return path;
}

// Volume shared by the handle tube and the body's wall, by Monte Carlo over boxes around the two ends
// (fixed seed; an estimate good to a few per cent).
double EstimateOverlap(const Curve& profile, const std::vector<Eigen::Vector3d>& path, double radius) {
  Pcg32 rng(20261212, 7);
  auto in_tube = [&](const Eigen::Vector3d& p) {
    const int n = static_cast<int>(path.size());
    if ((p - path[0]).dot(path[1] - path[0]) < 0.0) return false;
    if ((p - path[n - 1]).dot(path[n - 2] - path[n - 1]) < 0.0) return false;
    for (int i = 0; i + 1 < n; ++i) {
      const Eigen::Vector3d d = path[i + 1] - path[i];
      const double t = std::clamp((p - path[i]).dot(d) / d.squaredNorm(), 0.0, 1.0);
      if ((p - (path[i] + t * d)).norm() < radius) return true;
    }
    return false;
  };
  double total = 0.0;
  for (const Eigen::Vector3d& end : {path.front(), path.back()}) {
    const Eigen::Vector3d lo = end - Eigen::Vector3d(radius, 1.05 * radius, 1.05 * radius);
    const Eigen::Vector3d hi = end + Eigen::Vector3d(2.0 * radius, 1.05 * radius, 1.05 * radius);
    constexpr int kSamples = 200000;
    int hits = 0;
    for (int k = 0; k < kSamples; ++k) {
      const Eigen::Vector3d p = rng.UniformInBox(lo, hi);
      if (in_tube(p) && InsideProfile(profile, Vec2(std::hypot(p.x(), p.y()), p.z()))) ++hits;
    }
    total += (hi - lo).prod() * hits / kSamples;
  }
  return total;
}

// ---------------------------------------------------------------------------------------------------------
// The items
// ---------------------------------------------------------------------------------------------------------

constexpr int kSlices = 64;

KitchenItem Revolved(std::string name, ItemClass cls, Material mat, std::string description, double diameter,
                     double height, const ShellSpec& spec, double* z_shift = nullptr) {
  KitchenItem item;
  item.name = std::move(name);
  item.item_class = cls;
  item.material = std::move(mat);
  item.description = std::move(description);
  item.nominal_diameter = diameter;
  item.nominal_height = height;
  double shift = 0.0;
  item.profile = BuildShellProfile(spec, &shift);
  if (z_shift != nullptr) *z_shift = shift;
  item.components.push_back(MakeRevolved(item.profile, kSlices));
  item.mesh = item.components[0];
  return item;
}

// Plates and saucers: a flat well, a rising wall, a gently sloping rim, a foot ring under the well.
KitchenItem Plate(std::string name, ItemClass cls, std::string description, double diameter, double height,
                  const std::vector<Vec2>& mid_points, const std::vector<double>& fillets, double thickness,
                  std::function<double(double)> foot) {
  ShellSpec spec;
  spec.mid = RoundedPolyline(mid_points, fillets);
  spec.thickness = Constant(thickness);
  spec.foot = std::move(foot);
  spec.tolerance = 1e-4;
  spec.max_segment = 0.015;
  return Revolved(std::move(name), cls, Porcelain(), std::move(description), diameter, height, spec);
}

KitchenItem Bowl(std::string name, std::string description, double diameter, double height,
                 const std::vector<Vec2>& mid_points, const std::vector<double>& fillets, double thickness,
                 std::function<double(double)> foot) {
  ShellSpec spec;
  spec.mid = RoundedPolyline(mid_points, fillets);
  spec.thickness = Constant(thickness);
  spec.foot = std::move(foot);
  spec.tolerance = 1e-4;
  spec.max_segment = 0.012;
  return Revolved(std::move(name), ItemClass::kBowl, Porcelain(), std::move(description), diameter, height, spec);
}

// A mug: straight or conical wall on a thicker base with a low foot ring, and a handle whose two radial stubs
// end inside the wall (at the wall's midsurface radius, 0.5 mm short of it).
KitchenItem Mug(std::string name, std::string description, double diameter, double height, double r_bottom,
                double r_top, double wall, double base, double z_handle_top, double z_handle_bottom,
                double handle_reach, double handle_radius) {
  const double foot_h = 0.002;
  const double zc = foot_h + 0.5 * base;
  const double z_rim_mid = height - 0.5 * wall;  // the lip adds wall/2 on top
  const Vec2 bottom_corner(r_bottom, zc), rim(r_top, z_rim_mid);
  ShellSpec spec;
  spec.mid = RoundedPolyline({{0.0, zc}, bottom_corner, rim}, {0.0, 0.009, 0.0});
  spec.thickness = Blend(base, r_bottom - 0.008, wall, r_bottom + 0.006);
  spec.foot = FootRing(r_bottom - 0.014, foot_h, 0.004, 0.003);
  spec.tolerance = 1e-4;
  spec.max_segment = 0.010;
  double z_shift = 0.0;
  KitchenItem item = Revolved(std::move(name), ItemClass::kMug, Porcelain(), std::move(description), diameter,
                              height, spec, &z_shift);
  // The profile was shifted down by z_shift so that the foot ring stands on z = 0 (z_shift is ~0 by
  // construction); the midsurface line is in the unshifted frame.
  const double x_top = LerpRadius(bottom_corner, rim, z_handle_top + z_shift) - 0.0005;
  const double x_bottom = LerpRadius(bottom_corner, rim, z_handle_bottom + z_shift) - 0.0005;
  const double x_curve = std::max(x_top, x_bottom) + 0.008;
  item.handle_path = HandlePath(x_top, x_bottom, x_curve, z_handle_top, z_handle_bottom, handle_reach);
  item.handle_radius = handle_radius;
  item.components.push_back(MakeSweptTube(item.handle_path, handle_radius, 16));
  item.mesh.Append(item.components[1]);
  item.overlap_volume = EstimateOverlap(item.profile, item.handle_path, handle_radius);
  return item;
}

KitchenItem Tumbler() {
  const double wall = 0.0025, base = 0.008, height = 0.100;
  const double zc = 0.5 * base;
  ShellSpec spec;
  spec.mid = RoundedPolyline({{0.0, zc}, {0.0305, zc}, {0.0375 - 0.5 * wall, height - 0.5 * wall}},
                             {0.0, 0.008, 0.0});
  spec.thickness = Blend(base, 0.022, wall, 0.040);
  spec.tolerance = 1e-4;
  spec.max_segment = 0.010;
  return Revolved("tumbler", ItemClass::kTumbler, Glass(),
                  "tumbler, 7.5 cm rim diameter (6.3 cm base), 10 cm tall, 2.5 mm wall, 8 mm base", 0.075, height,
                  spec);
}

// Wine glass: the bowl is a thin shell about a half ellipse (thicker towards its bottom), the stem and foot
// a solid outline that replaces the bowl's outer surface near the axis; one revolved profile.
KitchenItem WineGlass() {
  const double a = 0.0411, b = 0.062, zc = 0.154;
  const double rim_r = 0.034;
  const double phi_end = M_PI - std::asin(rim_r / a);
  ShellSpec spec;
  const int steps = static_cast<int>(std::ceil(phi_end * std::max(a, b) / kDenseStep));
  for (int k = 0; k <= steps; ++k) {
    const double phi = phi_end * k / steps;
    spec.mid.emplace_back(a * std::sin(phi), zc - b * std::cos(phi));
  }
  spec.mid[0].x() = 0.0;
  spec.thickness = [](double, const Vec2& c) { return 0.0018 + 0.0042 * (1.0 - SmoothStep(0.0, 0.014, c.x())); };
  spec.lower_prefix = RoundedPolyline({{0.0, 0.0025},
                                       {0.0375, 0.0},
                                       {0.0375, 0.0028},
                                       {0.0100, 0.0085},
                                       {0.0035, 0.0200},
                                       {0.0035, 0.0790},
                                       {0.0065, 0.0880}},
                                      {0.0, 0.0012, 0.0012, 0.006, 0.006, 0.004, 0.0});
  spec.prefix_cut = 0.0075;
  spec.tolerance = 1.5e-4;
  spec.max_segment = 0.010;
  return Revolved("wine_glass", ItemClass::kGlass, Glass(),
                  "wine glass, bowl 8.4 cm wide (6.8 cm rim), 19 cm tall, 1.8 mm wall, 7 mm stem, 7.5 cm foot",
                  0.084, 0.190, spec);
}

}  // namespace

std::vector<std::string> KitchenItemNames() {
  return {"dinner_plate", "dinner_plate_coupe", "salad_plate", "saucer",      "soup_bowl", "cereal_bowl",
          "cereal_bowl_conical", "mug", "mug_tapered", "wine_glass", "tumbler"};
}

KitchenItem MakeKitchenItem(const std::string& name) {
  if (name == "dinner_plate") {
    const double t = 0.003, zc = 0.5 * t + 0.003;
    return Plate(name, ItemClass::kPlate, "dinner plate, 27 cm, rimmed, 3 mm porcelain, 16 cm foot ring", 0.270,
                 0.023, {{0.0, zc}, {0.080, zc}, {0.097, zc + 0.011}, {0.1335, zc + 0.0175}},
                 {0.0, 0.020, 0.012, 0.0}, t, FootRing(0.080, 0.003, 0.003, 0.003));
  }
  if (name == "dinner_plate_coupe") {
    const double t = 0.0026, zc = 0.5 * t + 0.0025;
    return Plate(name, ItemClass::kPlate, "dinner plate, 26 cm, flat coupe (no marked rim), 2.6 mm porcelain",
                 0.260, 0.017, {{0.0, zc}, {0.085, zc}, {0.1287, zc + 0.012}}, {0.0, 0.05, 0.0}, t,
                 FootRing(0.080, 0.0025, 0.003, 0.003));
  }
  if (name == "salad_plate") {
    const double t = 0.0028, zc = 0.5 * t + 0.0025;
    return Plate(name, ItemClass::kPlate, "salad plate, 21 cm, rimmed, 2.8 mm porcelain", 0.210, 0.020,
                 {{0.0, zc}, {0.062, zc}, {0.075, zc + 0.009}, {0.1036, zc + 0.0145}}, {0.0, 0.015, 0.010, 0.0},
                 t, FootRing(0.062, 0.0025, 0.003, 0.003));
  }
  if (name == "saucer") {
    const double t = 0.003, zc = 0.5 * t + 0.0025;
    return Plate(name, ItemClass::kSaucer, "saucer, 15 cm, cup well 5 cm, 3 mm porcelain", 0.150, 0.021,
                 {{0.0, zc}, {0.026, zc}, {0.034, zc + 0.0035}, {0.0735, zc + 0.016}}, {0.0, 0.006, 0.03, 0.0}, t,
                 FootRing(0.030, 0.0025, 0.003, 0.0025));
  }
  if (name == "soup_bowl") {
    const double t = 0.0035, zc = 0.5 * t + 0.005;
    return Bowl(name, "soup bowl, 20 cm wide, 5 cm tall (shallow), 3.5 mm porcelain", 0.200, 0.052,
                {{0.0, zc}, {0.040, zc}, {0.085, zc + 0.030}, {0.0983, zc + 0.044}}, {0.0, 0.06, 0.08, 0.0}, t,
                FootRing(0.040, 0.005, 0.004, 0.003));
  }
  if (name == "cereal_bowl") {
    const double t = 0.0035, zc = 0.5 * t + 0.006;
    return Bowl(name, "cereal bowl, 15 cm wide, 6.6 cm tall, rounded, 3.5 mm porcelain", 0.150, 0.066,
                {{0.0, zc}, {0.028, zc}, {0.060, zc + 0.030}, {0.0733, zc + 0.060}}, {0.0, 0.03, 0.10, 0.0}, t,
                FootRing(0.030, 0.006, 0.004, 0.0025));
  }
  if (name == "cereal_bowl_conical") {
    const double t = 0.004, zc = 0.5 * t + 0.007;
    return Bowl(name, "cereal bowl, 16 cm wide, 7.3 cm tall, conical, 4 mm porcelain", 0.160, 0.073,
                {{0.0, zc}, {0.032, zc}, {0.0785, zc + 0.066}}, {0.0, 0.03, 0.0}, t,
                FootRing(0.032, 0.007, 0.004, 0.0025));
  }
  if (name == "mug") {
    return Mug(name, "coffee mug, 8 cm diameter, 9.5 cm tall, straight 4 mm wall, 6 mm base, C handle", 0.080,
               0.095, 0.038, 0.038, 0.004, 0.006, 0.076, 0.024, 0.022, 0.005);
  }
  if (name == "mug_tapered") {
    return Mug(name, "coffee mug, conical, 7 cm base to 8.6 cm rim, 10.5 cm tall, 3.5 mm wall, C handle", 0.086,
               0.105, 0.03325, 0.04125, 0.0035, 0.006, 0.0855, 0.0305, 0.020, 0.0045);
  }
  if (name == "wine_glass") return WineGlass();
  if (name == "tumbler") return Tumbler();
  DISHLOAD_THROW_UNLESS(false, "MakeKitchenItem: unknown item '" << name << "'");
  return {};
}

std::vector<KitchenItem> MakeKitchenItems() {
  std::vector<KitchenItem> items;
  for (const std::string& name : KitchenItemNames()) items.push_back(MakeKitchenItem(name));
  return items;
}

}  // namespace dishload
