// Level-set fields: exactness at nodes, exact reproduction of affine functions, the analytic gradient
// against finite differences of the interpolant, the interpolation error of a sphere's distance against
// its a-priori bound, the outside extension, thread-count independence, files (round trip and every kind
// of bad file) and bad configs.
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <limits>
#include <sstream>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include <omp.h>

#include <catch2/catch.hpp>

#include "common/test_util.h"
#include "dishload/core/error.h"
#include "dishload/core/log.h"
#include "dishload/core/random.h"
#include "dishload/geometry/level_set.h"
#include "dishload/geometry/mesh_tree.h"
#include "dishload/geometry/primitives.h"

using dishload::LevelSetConfig;
using dishload::LevelSetField;
using Eigen::Vector3d;

namespace {

// Unit roundoff of the float samples: a stored value v carries an error <= kFloatEps |v|.
constexpr double kFloatEps = 0x1p-24;

struct SphereSdf {
  Vector3d center{0.01, -0.02, 0.03};
  double radius{0.1};
  double operator()(const Vector3d& p) const { return (p - center).norm() - radius; }
  Eigen::AlignedBox3d bounds() const {
    return {center.array() - radius, center.array() + radius};
  }
};

// Uniform point in the grid box of `field`, shrunk by `margin` on every side.
Vector3d PointInBox(const LevelSetField& field, dishload::Pcg32* rng, double margin = 0.0) {
  const Eigen::AlignedBox3d b = field.bounds();
  return rng->UniformInBox(b.min().array() + margin, b.max().array() - margin);
}

std::vector<unsigned char> ReadBytes(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

void WriteBytes(const std::string& path, const std::vector<unsigned char>& bytes) {
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out.write(reinterpret_cast<const char*>(bytes.data()), static_cast<std::streamsize>(bytes.size()));
}

// Load(path) must throw a FileError about `path` whose message contains `expected`.
void CheckLoadFails(const std::string& path, const std::string& expected) {
  CAPTURE(path, expected);
  try {
    LevelSetField::Load(path);
    FAIL("Load accepted a bad file");
  } catch (const dishload::FileError& e) {
    CAPTURE(e.what());
    CHECK(e.path() == path);
    CHECK(std::string(e.what()).find(path) == 0);
    CHECK(std::string(e.what()).find(expected) != std::string::npos);
  }
}

// Restores the OpenMP thread count on scope exit.
struct ThreadCountGuard {
  int saved{omp_get_max_threads()};
  ~ThreadCountGuard() { omp_set_num_threads(saved); }
};

}  // namespace

TEST_CASE("level_set: grid layout covers the padded bounds, centred", "[geometry][level_set]") {
  const Eigen::AlignedBox3d bounds(Vector3d(-0.1, 0.0, 0.2), Vector3d(0.1, 0.05, 0.3));
  LevelSetConfig config;
  config.resolution = 40;
  config.padding = 0.01;
  Vector3d origin;
  double h = 0.0;
  Eigen::Vector3i dims;
  dishload::CalcLevelSetGrid(bounds, config, &origin, &h, &dims);
  // Longest padded axis: 0.22 m in 40 voxels exactly, no extra voxel from rounding.
  CHECK(h == Approx(0.22 / 40).epsilon(1e-14));
  CHECK(dims.x() == 41);
  const Vector3d upper = origin + h * (dims.array() - 1).cast<double>().matrix();
  for (int a = 0; a < 3; ++a) {
    CAPTURE(a);
    CHECK(origin[a] <= bounds.min()[a] - config.padding + 1e-12);
    CHECK(upper[a] >= bounds.max()[a] + config.padding - 1e-12);
    CHECK(upper[a] - origin[a] < bounds.max()[a] - bounds.min()[a] + 2 * config.padding + h + 1e-12);
    CHECK(0.5 * (origin[a] + upper[a]) == Approx(bounds.center()[a]).margin(1e-12));
  }
  config.voxel_size = 0.004;
  dishload::CalcLevelSetGrid(bounds, config, &origin, &h, &dims);
  CHECK(h == 0.004);
  CHECK(dims == Eigen::Vector3i(56, 19, 31));  // ceil(0.22 / .004) = 55, ceil(0.07/.004) = 18, ceil(.12/.004) = 30
}

TEST_CASE("level_set: raw samples, x fastest, and cell faces take the larger cell", "[geometry][level_set]") {
  // psi = max(x - h, 0) + 10 y + 100 z on a 3 x 2 x 2 grid: slope 0 along x in cell 0, 1 in cell 1.
  const double h = 0.5;
  const Eigen::Vector3i dims(3, 2, 2);
  std::vector<float> values;
  for (int k = 0; k < 2; ++k)
    for (int j = 0; j < 2; ++j)
      for (int i = 0; i < 3; ++i) values.push_back(static_cast<float>(std::max(i * h - h, 0.0) + 10 * j + 100 * k));
  const Vector3d origin(1.0, -2.0, 3.0);
  const LevelSetField field(origin, h, dims, values);
  CHECK(field.num_nodes() == 12);
  CHECK(field.node_value(2, 1, 0) == 10.5f);
  CHECK(field.node_value(0, 0, 1) == 100.0f);
  CHECK(field.Value(field.node_position(2, 1, 1)) == 110.5);
  CHECK(field.bounds().max() == origin + Vector3d(1.0, 0.5, 0.5));
  CHECK(field.Contains(field.node_position(2, 1, 1)));
  CHECK_FALSE(field.Contains(field.node_position(2, 1, 1) + Vector3d(1e-12, 0.0, 0.0)));
  // The slopes along y and z are 10 and 100 per voxel of 0.5 m: 20 and 200 per metre.
  CHECK(field.Gradient(origin + Vector3d(0.25, 0.1, 0.1)) == Vector3d(0.0, 20.0, 200.0));
  CHECK(field.Gradient(origin + Vector3d(0.75, 0.1, 0.1)) == Vector3d(1.0, 20.0, 200.0));
  CHECK(field.Gradient(origin + Vector3d(0.5, 0.1, 0.1)).x() == 1.0);  // on the face: the cell above
  CHECK(field.Gradient(origin + Vector3d(1.0, 0.1, 0.1)).x() == 1.0);  // upper box face: the last cell
  CHECK(field.Gradient(origin + Vector3d(0.0, 0.1, 0.1)).x() == 0.0);  // lower box face: the first cell
}

TEST_CASE("level_set: exact at grid nodes", "[geometry][level_set]") {
  const SphereSdf sphere;
  LevelSetConfig config;
  config.resolution = 20;
  const LevelSetField field = dishload::BuildLevelSet(sphere, sphere.bounds(), config);
  int mismatches = 0;
  double worst = 0.0;
  for (int k = 0; k < field.dims().z(); ++k) {
    for (int j = 0; j < field.dims().y(); ++j) {
      for (int i = 0; i < field.dims().x(); ++i) {
        const Vector3d p = field.node_position(i, j, k);
        // The sample is the float of the exact value at the node, bit for bit...
        if (field.node_value(i, j, k) != static_cast<float>(sphere(p))) ++mismatches;
        // ... and the interpolant returns it (up to the rounding of (p - origin) / h near an integer).
        worst = std::max(worst, std::abs(field.Value(p) - field.node_value(i, j, k)));
        Vector3d g;
        worst = std::max(worst, std::abs(field.ValueAndGradient(p, &g) - field.node_value(i, j, k)));
      }
    }
  }
  CHECK(mismatches == 0);
  CHECK(worst <= 1e-15);
}

TEST_CASE("level_set: trilinear reproduces affine functions, value and gradient", "[geometry][level_set]") {
  dishload::Pcg32 rng(dishload::test::TestSeed(), 1);
  const int cases = dishload::test::TestCount(20);
  const int points = 200;
  int value_violations = 0, gradient_violations = 0, outside_violations = 0;
  for (int c = 0; c < cases; ++c) {
    const Vector3d a = rng.UnitVector() * rng.Uniform(0.5, 2.0);
    const double b = rng.Uniform(-0.1, 0.1);
    auto f = [&](const Vector3d& p) { return a.dot(p) + b; };
    const Vector3d center = rng.UniformInBox(Vector3d::Constant(-0.5), Vector3d::Constant(0.5));
    const Eigen::AlignedBox3d bounds(center.array() - 0.1, center.array() + rng.Uniform(0.05, 0.2));
    LevelSetConfig config;
    config.resolution = 8 + static_cast<int>(rng.Below(16));
    config.padding = 0.0;
    const LevelSetField field = dishload::BuildLevelSet(f, bounds, config);
    // Every node value is f rounded to float; the interpolant is a convex combination of node values, so
    // the value is off by <= kFloatEps max|f| and each gradient component, a combination of differences
    // over h, by <= 2 kFloatEps max|f| / h; double roundoff adds far less (the factor 2 covers it).
    double max_f = 0.0;
    for (float v : field.values()) max_f = std::max(max_f, std::abs(static_cast<double>(v)));
    const double value_tol = 2 * kFloatEps * max_f;
    const double grad_tol = 2 * 2 * kFloatEps * max_f / field.voxel_size();
    for (int q = 0; q < points; ++q) {
      const Vector3d p = PointInBox(field, &rng);
      Vector3d g;
      const double v = field.ValueAndGradient(p, &g);
      if (std::abs(v - f(p)) > value_tol) ++value_violations;
      if ((g - a).cwiseAbs().maxCoeff() > grad_tol) ++gradient_violations;
      // Outside: f at the clamped point C plus the distance to the box, gradient a with the clamped axes
      // zeroed plus the unit vector from C.
      const Vector3d p_out = p + rng.UnitVector() * rng.Uniform(0.01, 0.3);
      if (!field.Contains(p_out)) {
        const Vector3d c_out = p_out.cwiseMax(field.bounds().min()).cwiseMin(field.bounds().max());
        Vector3d g_expected = a;
        for (int k = 0; k < 3; ++k) {
          if (p_out[k] != c_out[k]) g_expected[k] = 0.0;
        }
        g_expected += (p_out - c_out).normalized();
        Vector3d g_out;
        const double v_out = field.ValueAndGradient(p_out, &g_out);
        if (std::abs(v_out - (f(c_out) + (p_out - c_out).norm())) > value_tol ||
            (g_out - g_expected).cwiseAbs().maxCoeff() > grad_tol) {
          ++outside_violations;
        }
      }
    }
  }
  CHECK(value_violations == 0);
  CHECK(gradient_violations == 0);
  CHECK(outside_violations == 0);
}

TEST_CASE("level_set: gradient is the derivative of the interpolant (finite differences)", "[geometry][level_set]") {
  const SphereSdf sphere;
  LevelSetConfig config;
  config.resolution = 16;
  const LevelSetField field = dishload::BuildLevelSet(sphere, sphere.bounds(), config);
  const double h = field.voxel_size();
  dishload::Pcg32 rng(dishload::test::TestSeed(), 2);
  const int count = dishload::test::TestCount(2000);
  int inside_violations = 0, outside_violations = 0;
  std::string first_failure;
  for (int q = 0; q < count; ++q) {
    // Inside: a point away from the cell faces, so that +-e stays in one cell, where the interpolant is
    // linear along each axis and the central difference is exact up to roundoff (|v| eps / e ~ 1e-9).
    Eigen::Vector3i cell;
    Vector3d p;
    for (int a = 0; a < 3; ++a) {
      cell[a] = static_cast<int>(rng.Below(static_cast<std::uint32_t>(field.dims()[a] - 1)));
      p[a] = field.origin()[a] + h * (cell[a] + rng.Uniform(0.05, 0.95));
    }
    const double e = 1e-3 * h;
    Vector3d g;
    field.ValueAndGradient(p, &g);
    Vector3d fd;
    for (int a = 0; a < 3; ++a) {
      fd[a] = (field.Value(p + e * Vector3d::Unit(a)) - field.Value(p - e * Vector3d::Unit(a))) / (2 * e);
    }
    if ((fd - g).norm() > 1e-7) ++inside_violations;
    if ((field.Gradient(p) - g).norm() != 0.0) ++inside_violations;

    // Outside: psi(C) + |Q - C| is smooth while the same axes stay clamped and C stays inside a cell;
    // the interpolant at C is linear along each free axis, and the central difference of |Q - C| is off by
    // about e^2 |d'''| / 6 <= e^2 / |Q - C|^2 per axis.
    const Vector3d p_out = p + rng.UnitVector() * rng.Uniform(0.2, 0.4);
    if (field.Contains(p_out)) continue;
    const Vector3d lo = field.bounds().min(), hi = field.bounds().max();
    bool smooth = true;
    for (int a = 0; a < 3; ++a) {
      if (std::abs(p_out[a] - lo[a]) < 10 * e || std::abs(p_out[a] - hi[a]) < 10 * e) smooth = false;
      const double t = (p_out[a] - lo[a]) / h;
      if (p_out[a] > lo[a] && p_out[a] < hi[a] && std::abs(t - std::round(t)) < 0.01) smooth = false;
    }
    if (!smooth) continue;
    Vector3d g_out;
    field.ValueAndGradient(p_out, &g_out);
    for (int a = 0; a < 3; ++a) {
      fd[a] = (field.Value(p_out + e * Vector3d::Unit(a)) - field.Value(p_out - e * Vector3d::Unit(a))) / (2 * e);
    }
    const double dist = (p_out - p_out.cwiseMax(lo).cwiseMin(hi)).norm();
    if ((fd - g_out).norm() > 1e-7 + 2 * (e / dist) * (e / dist)) {
      ++outside_violations;
      std::ostringstream os;
      os << "outside FD mismatch at " << p_out.transpose() << ": fd " << fd.transpose() << ", gradient "
         << g_out.transpose();
      first_failure = os.str();
    }
  }
  CAPTURE(first_failure);
  CHECK(inside_violations == 0);
  CHECK(outside_violations == 0);
}

// A priori bound for f in C^2 on a cell of edge h. Trilinear interpolation is Ix Iy Iz, and
//   f - Ix Iy Iz f = (f - Ix f) + Ix (f - Iy f) + Ix Iy (f - Iz f),
// each 1-D linear interpolation error is <= h^2/8 max|f_aa| and Ix, Iy are convex combinations, so
//   |f - I f| <= h^2 / 8 (max|f_xx| + max|f_yy| + max|f_zz|)   over the cell.
// For f = |p - c| - R the Hessian is (I - n n^T) / r, so |f_aa| <= 1 / r and the bound is 3 h^2 / (8 r_min)
// with r_min = min |p - c| over the cell >= |Q - c| - sqrt(3) h. f is convex, so I f >= f (the interpolant
// of a convex function lies above it). The gradient component along x is a convex combination of
// difference quotients f_x(xi, y', z') at points within sqrt(3) h of Q, so each component is off by
// <= sqrt(3) h max|Hessian| = sqrt(3) h / r_min and the vector by <= 3 h / r_min. Float storage adds
// kFloatEps max|f| to the value and 2 sqrt(3) kFloatEps max|f| / h to the gradient.
TEST_CASE("level_set: sphere distance error within the trilinear bound, O(h^2)", "[geometry][level_set]") {
  const SphereSdf sphere;
  dishload::Pcg32 rng(dishload::test::TestSeed(), 3);
  const int count = dishload::test::TestCount(4000);
  double previous_max = 0.0;
  for (int resolution : {16, 32, 64}) {
    CAPTURE(resolution);
    LevelSetConfig config;
    config.resolution = resolution;
    config.padding = 0.02;
    const LevelSetField field = dishload::BuildLevelSet(sphere, sphere.bounds(), config);
    const double h = field.voxel_size();
    double max_f = 0.0;
    for (float v : field.values()) max_f = std::max(max_f, std::abs(static_cast<double>(v)));
    const double float_value = kFloatEps * max_f, float_grad = 2 * std::sqrt(3.0) * kFloatEps * max_f / h;
    int value_violations = 0, gradient_violations = 0, below = 0;
    double max_error = 0.0, max_ratio = 0.0, max_unit = 0.0, shell_error = 0.0;
    int in_shell = 0;
    for (int q = 0; q < count; ++q) {
      const Vector3d p = PointInBox(field, &rng);
      const double r_min = (p - sphere.center).norm() - std::sqrt(3.0) * h;
      if (r_min < 0.25 * sphere.radius) continue;  // keep away from the kink at the centre
      Vector3d g;
      const double v = field.ValueAndGradient(p, &g);
      const double error = v - sphere(p);
      const double bound = 3 * h * h / (8 * r_min);
      if (std::abs(error) > bound + float_value) ++value_violations;
      if (error < -float_value) ++below;
      const Vector3d n = (p - sphere.center).normalized();
      if ((g - n).norm() > 3 * h / r_min + float_grad) ++gradient_violations;
      max_error = std::max(max_error, std::abs(error));
      const double r = (p - sphere.center).norm();
      if (r > 0.75 * sphere.radius && r < 1.5 * sphere.radius) {
        shell_error = std::max(shell_error, std::abs(error));
        ++in_shell;
      }
      max_ratio = std::max(max_ratio, std::abs(error) / bound);
      max_unit = std::max(max_unit, std::abs(g.norm() - 1.0));
    }
    CHECK(value_violations == 0);
    CHECK(gradient_violations == 0);
    CHECK(below == 0);
    CHECK(max_ratio <= 1.0);
    CHECK(max_unit <= 3 * h / (0.25 * sphere.radius));
    UNSCOPED_INFO("h = " << h << " m: max |error| = " << max_error << " m (" << shell_error
                         << " m for 0.75 R < r < 1.5 R), max error / bound = " << max_ratio
                         << ", max ||grad| - 1| = " << max_unit);
    // Halving h divides the worst error near the surface (a region fixed for every h) by about 4: second
    // order.
    // (Only meaningful with enough samples for the maximum to be near the supremum.)
    if (previous_max > 0.0 && in_shell >= 500) CHECK(shell_error < previous_max / 3.0);
    previous_max = shell_error;
  }
}

TEST_CASE("level_set: outside the grid the field grows with the distance to the box", "[geometry][level_set]") {
  const SphereSdf sphere;
  LevelSetConfig config;
  config.resolution = 24;
  config.padding = 0.02;
  const LevelSetField field = dishload::BuildLevelSet(sphere, sphere.bounds(), config);
  dishload::Pcg32 rng(dishload::test::TestSeed(), 4);
  const int count = dishload::test::TestCount(1000);
  int not_upper = 0, not_pulled_back = 0, discontinuous = 0;
  const double h = field.voxel_size();
  for (int q = 0; q < count; ++q) {
    const Vector3d p = sphere.center + rng.UnitVector() * rng.Uniform(0.2, 2.0);
    if (field.Contains(p)) continue;
    Vector3d g;
    const double v = field.ValueAndGradient(p, &g);
    // An upper bound of the true distance (the clamped point is within h^2 / (8 r) of exact).
    if (v < sphere(p) - h * h) ++not_upper;
    // A step against the gradient reduces the value: the matcher is pulled back toward the object.
    if (!(g.dot(p - sphere.center) > 0.0) || !(field.Value(p - 1e-3 * g.normalized()) < v)) ++not_pulled_back;
    // Continuity across the box: the value just inside equals psi(C) and the outside one adds |Q - C|.
    const Vector3d c = p.cwiseMax(field.bounds().min()).cwiseMin(field.bounds().max());
    if (std::abs(v - field.Value(c) - (p - c).norm()) > 1e-12) ++discontinuous;
  }
  CHECK(not_upper == 0);
  CHECK(not_pulled_back == 0);
  CHECK(discontinuous == 0);
  // NaN in, NaN out (no out-of-range cell index).
  CHECK(std::isnan(field.Value(Vector3d(std::nan(""), 0.0, 0.0))));
  CHECK(std::isnan(field.Gradient(Vector3d(0.0, INFINITY, 0.0)).x()));
}

TEST_CASE("level_set: batch queries equal single queries bit for bit", "[geometry][level_set]") {
  const SphereSdf sphere;
  const LevelSetField field = dishload::BuildLevelSet(sphere, sphere.bounds());
  dishload::Pcg32 rng(dishload::test::TestSeed(), 5);
  const int n = 10000;  // above the parallel threshold
  Eigen::Matrix3Xd p(3, n);
  for (int q = 0; q < n; ++q) p.col(q) = rng.UniformInBox(Vector3d::Constant(-0.3), Vector3d::Constant(0.3));
  Eigen::VectorXd values, values2;
  Eigen::Matrix3Xd grads;
  field.Values(p, &values);
  field.ValuesAndGradients(p, &values2, &grads);
  REQUIRE(values.size() == n);
  REQUIRE(grads.cols() == n);
  int mismatches = 0;
  for (int q = 0; q < n; ++q) {
    Vector3d g;
    const double v = field.ValueAndGradient(p.col(q), &g);
    if (v != values[q] || v != values2[q] || g != grads.col(q) || field.Value(p.col(q)) != v) ++mismatches;
  }
  CHECK(mismatches == 0);
}

TEST_CASE("level_set: the build does not depend on the thread count", "[geometry][level_set]") {
  ThreadCountGuard guard;
  const SphereSdf sphere;
  LevelSetConfig config;
  config.resolution = 40;
  for (const double band : {std::numeric_limits<double>::infinity(), 0.02}) {
    CAPTURE(band);
    config.narrow_band = band;
    omp_set_num_threads(1);
    const LevelSetField one = dishload::BuildLevelSet(sphere, sphere.bounds(), config);
    omp_set_num_threads(2);
    const LevelSetField two = dishload::BuildLevelSet(sphere, sphere.bounds(), config);
    REQUIRE(one.values().size() == two.values().size());
    CHECK(std::memcmp(one.values().data(), two.values().data(), one.values().size() * sizeof(float)) == 0);
    CHECK(one.origin() == two.origin());
    CHECK(one.voxel_size() == two.voxel_size());
  }
}

TEST_CASE("level_set: narrow band clamps the samples exactly", "[geometry][level_set]") {
  const SphereSdf sphere;
  LevelSetConfig config;
  config.resolution = 48;
  config.padding = 0.05;
  config.narrow_band = 0.015;
  const LevelSetField banded = dishload::BuildLevelSet(sphere, sphere.bounds(), config);
  // Every node equals the clamped exact value, whether it was evaluated or filled by a skipped block.
  int mismatches = 0, clamped = 0;
  for (int k = 0; k < banded.dims().z(); ++k) {
    for (int j = 0; j < banded.dims().y(); ++j) {
      for (int i = 0; i < banded.dims().x(); ++i) {
        const double d = sphere(banded.node_position(i, j, k));
        const double expected = std::min(std::max(d, -config.narrow_band), config.narrow_band);
        if (banded.node_value(i, j, k) != static_cast<float>(expected)) ++mismatches;
        if (std::abs(d) >= config.narrow_band) ++clamped;
      }
    }
  }
  CHECK(mismatches == 0);
  CHECK(clamped > banded.num_nodes() / 2);  // the band really cut most of the grid
  const Vector3d far = sphere.center + Vector3d(0.14, 0.0, 0.0);
  CHECK(banded.Value(far) == Approx(config.narrow_band).margin(1e-7));
  CHECK(banded.Gradient(far).norm() < 1e-6);
}

TEST_CASE("level_set: save and load round trip is exact, the write is atomic", "[geometry][level_set]") {
  const SphereSdf sphere;
  LevelSetConfig config;
  config.resolution = 24;
  config.narrow_band = 0.05;
  const LevelSetField field = dishload::BuildLevelSet(sphere, sphere.bounds(), config, 0x1234abcdULL);
  const std::string dir = dishload::test::ScratchDir() + "/level_set_roundtrip";
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  const std::string path = dir + "/sphere.dlls";
  field.Save(path);
  const LevelSetField loaded = LevelSetField::Load(path);
  CHECK(loaded.dims() == field.dims());
  CHECK(loaded.origin() == field.origin());
  CHECK(loaded.voxel_size() == field.voxel_size());
  CHECK(loaded.source_fingerprint() == 0x1234abcdULL);
  CHECK(dishload::SameLevelSetConfig(loaded.config(), config));
  CHECK(loaded.config().max_nodes == config.max_nodes);
  REQUIRE(loaded.values().size() == field.values().size());
  CHECK(std::memcmp(loaded.values().data(), field.values().data(), field.values().size() * sizeof(float)) == 0);
  // Header 112 bytes + 4 per node + 8-byte checksum.
  CHECK(std::filesystem::file_size(path) == 112 + 4 * field.values().size() + 8);
  // Saving again over the file gives the same bytes and leaves no temporary file behind.
  const std::vector<unsigned char> first = ReadBytes(path);
  loaded.Save(path);
  CHECK(ReadBytes(path) == first);
  int entries = 0;
  for (const auto& entry : std::filesystem::directory_iterator(dir)) {
    (void)entry;
    ++entries;
  }
  CHECK(entries == 1);
  // A directory that does not exist is a FileError naming the path.
  const std::string nowhere = dir + "/no/such/dir/x.dlls";
  CHECK_THROWS_AS(field.Save(nowhere), dishload::FileError);
}

TEST_CASE("level_set: bad files are FileErrors naming the file", "[geometry][level_set]") {
  const SphereSdf sphere;
  LevelSetConfig config;
  config.resolution = 12;
  const LevelSetField field = dishload::BuildLevelSet(sphere, sphere.bounds(), config);
  const std::string dir = dishload::test::ScratchDir() + "/level_set_bad";
  std::filesystem::create_directories(dir);
  const std::string good = dir + "/good.dlls";
  field.Save(good);
  const std::vector<unsigned char> bytes = ReadBytes(good);
  REQUIRE(bytes.size() > 200);

  SECTION("missing") { CheckLoadFails(dir + "/missing.dlls", "does not exist"); }
  SECTION("wrong magic") {
    std::vector<unsigned char> b = bytes;
    b[0] = 'X';
    WriteBytes(dir + "/magic.dlls", b);
    CheckLoadFails(dir + "/magic.dlls", "wrong magic");
  }
  SECTION("other version") {
    std::vector<unsigned char> b = bytes;
    b[8] = 2;  // little-endian u32 version at offset 8
    WriteBytes(dir + "/version.dlls", b);
    CheckLoadFails(dir + "/version.dlls", "version 2");
  }
  SECTION("truncated data") {
    std::vector<unsigned char> b(bytes.begin(), bytes.end() - 100);
    WriteBytes(dir + "/truncated.dlls", b);
    CheckLoadFails(dir + "/truncated.dlls", "truncated");
  }
  SECTION("truncated header") {
    std::vector<unsigned char> b(bytes.begin(), bytes.begin() + 40);
    WriteBytes(dir + "/short.dlls", b);
    CheckLoadFails(dir + "/short.dlls", "truncated");
    WriteBytes(dir + "/empty.dlls", {});
    CheckLoadFails(dir + "/empty.dlls", "truncated");
  }
  SECTION("trailing bytes") {
    std::vector<unsigned char> b = bytes;
    b.push_back(0);
    WriteBytes(dir + "/trailing.dlls", b);
    CheckLoadFails(dir + "/trailing.dlls", "trailing bytes");
  }
  SECTION("flipped byte: bad checksum") {
    dishload::Pcg32 rng(dishload::test::TestSeed(), 6);
    const int flips = dishload::test::TestCount(20);
    for (int f = 0; f < flips; ++f) {
      std::vector<unsigned char> b = bytes;
      // Anywhere in the origin, voxel size, fingerprint, config, data or checksum.
      const std::size_t at = 32 + rng.Below(static_cast<std::uint32_t>(b.size() - 32));
      b[at] ^= static_cast<unsigned char>(1u << rng.Below(8));
      CAPTURE(at);
      WriteBytes(dir + "/flipped.dlls", b);
      CheckLoadFails(dir + "/flipped.dlls", "checksum mismatch");
    }
  }
  SECTION("corrupt dims") {
    std::vector<unsigned char> b = bytes;
    b[19] = 0x7f;  // dims.x becomes huge
    WriteBytes(dir + "/dims.dlls", b);
    CheckLoadFails(dir + "/dims.dlls", "implausible dims");
  }
}

TEST_CASE("level_set: nonsense input is InvalidInput", "[geometry][level_set]") {
  const SphereSdf sphere;
  struct Case {
    const char* name;
    LevelSetConfig config;
  };
  auto with = [](auto set) {
    LevelSetConfig c;
    set(&c);
    return c;
  };
  const std::vector<Case> cases = {
      {"negative voxel size", with([](LevelSetConfig* c) { c->voxel_size = -0.01; })},
      {"NaN voxel size", with([](LevelSetConfig* c) { c->voxel_size = std::nan(""); })},
      {"infinite voxel size", with([](LevelSetConfig* c) { c->voxel_size = INFINITY; })},
      {"zero resolution", with([](LevelSetConfig* c) { c->resolution = 0; })},
      {"negative padding", with([](LevelSetConfig* c) { c->padding = -0.001; })},
      {"NaN padding", with([](LevelSetConfig* c) { c->padding = std::nan(""); })},
      {"zero narrow band", with([](LevelSetConfig* c) { c->narrow_band = 0.0; })},
      {"NaN narrow band", with([](LevelSetConfig* c) { c->narrow_band = std::nan(""); })},
      {"too many voxels", with([](LevelSetConfig* c) { c->voxel_size = 1e-5; })},
      {"too many voxels by resolution", with([](LevelSetConfig* c) { c->resolution = 1 << 20; })},
      {"tiny max_nodes", with([](LevelSetConfig* c) { c->max_nodes = 4; })},
  };
  for (const Case& c : cases) {
    CAPTURE(c.name);
    CHECK_THROWS_AS(dishload::BuildLevelSet(sphere, sphere.bounds(), c.config), dishload::InvalidInput);
  }
  // Bounds: empty, NaN, a point with no padding.
  CHECK_THROWS_AS(dishload::BuildLevelSet(sphere, Eigen::AlignedBox3d()), dishload::InvalidInput);
  CHECK_THROWS_AS(dishload::BuildLevelSet(sphere, Eigen::AlignedBox3d(Vector3d(std::nan(""), 0, 0), Vector3d::Ones())),
                  dishload::InvalidInput);
  LevelSetConfig no_pad;
  no_pad.padding = 0.0;
  CHECK_THROWS_AS(dishload::BuildLevelSet(sphere, Eigen::AlignedBox3d(Vector3d::Zero(), Vector3d::Zero()), no_pad),
                  dishload::InvalidInput);
  // A source that returns NaN somewhere, an empty function, one that throws (rethrown as it is).
  auto nan_inside = [&](const Vector3d& p) { return sphere(p) < -0.05 ? std::nan("") : sphere(p); };
  CHECK_THROWS_AS(dishload::BuildLevelSet(nan_inside, sphere.bounds()), dishload::InvalidInput);
  CHECK_THROWS_AS(dishload::BuildLevelSet(dishload::SignedDistanceFunction(), sphere.bounds()), dishload::InvalidInput);
  auto throws = [](const Vector3d& p) -> double {
    if (p.x() > 0.05) throw std::out_of_range("source failed");
    return 0.0;
  };
  CHECK_THROWS_AS(dishload::BuildLevelSet(throws, sphere.bounds()), std::out_of_range);
  // The raw constructor checks its data.
  CHECK_THROWS_AS(LevelSetField(Vector3d::Zero(), 0.1, Eigen::Vector3i(2, 2, 2), std::vector<float>(7)),
                  dishload::InvalidInput);
  CHECK_THROWS_AS(LevelSetField(Vector3d::Zero(), 0.0, Eigen::Vector3i(2, 2, 2), std::vector<float>(8)),
                  dishload::InvalidInput);
  CHECK_THROWS_AS(LevelSetField(Vector3d::Zero(), 0.1, Eigen::Vector3i(1, 2, 2), std::vector<float>(4)),
                  dishload::InvalidInput);
  std::vector<float> with_inf(8, 0.0f);
  with_inf[3] = INFINITY;
  CHECK_THROWS_AS(LevelSetField(Vector3d::Zero(), 0.1, Eigen::Vector3i(2, 2, 2), with_inf), dishload::InvalidInput);
}

// -----------------------------------------------------------------------------------------------------
// Fields of meshes (MeshTree::SignedDistance) and the cache.

namespace {

// Signed distance of the axis-aligned box of half extents b centred at the origin (exact).
double BoxSdf(const Vector3d& p, const Vector3d& b) {
  const Vector3d q = p.cwiseAbs() - b;
  return q.cwiseMax(0.0).norm() + std::min(q.maxCoeff(), 0.0);
}

// Which affine piece of the box distance p lies in: outside with one positive component (+1 + axis),
// inside with the largest component on `axis` (-1 - axis), or 0 near an edge or corner (not affine).
int BoxPiece(const Vector3d& p, const Vector3d& b) {
  const Vector3d q = p.cwiseAbs() - b;
  Eigen::Index axis = 0;
  const double m = q.maxCoeff(&axis);
  const int sign_axis = static_cast<int>(axis) * 2 + (p[axis] > 0.0 ? 1 : 0);
  if (m <= 0.0) return -1 - sign_axis;
  if ((q.array() > 0.0).count() == 1) return 1 + sign_axis;
  return 0;
}

}  // namespace

TEST_CASE("level_set: field of a MeshTree sphere matches the analytic distance", "[geometry][level_set]") {
  const double radius = 0.05;
  const int slices = 64, stacks = 32;
  const dishload::MeshTree tree = dishload::MeshTree::Build(dishload::MakeSphere(radius, slices, stacks));
  LevelSetConfig config;
  config.resolution = 32;
  config.padding = 0.01;
  const LevelSetField field = dishload::BuildLevelSet(tree, config);
  CHECK(field.source_fingerprint() == dishload::CalcMeshFingerprint(tree.mesh()));
  // Nodes are the float of the exact tree distance.
  int node_mismatches = 0;
  for (int k = 0; k < field.dims().z(); k += 3) {
    for (int j = 0; j < field.dims().y(); ++j) {
      for (int i = 0; i < field.dims().x(); ++i) {
        const Vector3d p = field.node_position(i, j, k);
        if (field.node_value(i, j, k) != static_cast<float>(tree.SignedDistance(p).signed_distance)) ++node_mismatches;
      }
    }
  }
  CHECK(node_mismatches == 0);
  // The inscribed polyhedron is within gap = R (1 - cos a) of the sphere, a = the larger angular step, so
  // its signed distance is within gap of the sphere's; the interpolant, a convex combination, keeps that
  // and adds the sphere's trilinear bound 3 h^2 / (8 r_min) (see the sphere test) and float rounding.
  const double gap = radius * (1.0 - std::cos(std::max(2 * M_PI / slices, M_PI / stacks)));
  const double h = field.voxel_size();
  dishload::Pcg32 rng(dishload::test::TestSeed(), 7);
  const int count = dishload::test::TestCount(2000);
  int violations = 0, tested = 0;
  double max_error = 0.0, sum_normal_error = 0.0;
  for (int q = 0; q < count; ++q) {
    const Vector3d p = PointInBox(field, &rng);
    const double r_min = p.norm() - std::sqrt(3.0) * h;
    if (r_min < 0.25 * radius) continue;
    ++tested;
    Vector3d g;
    const double error = std::abs(field.ValueAndGradient(p, &g) - (p.norm() - radius));
    if (error > gap + 3 * h * h / (8 * r_min) + kFloatEps * 0.2) ++violations;
    max_error = std::max(max_error, error);
    sum_normal_error += (g - p.normalized()).norm();
  }
  CAPTURE(gap, h, max_error);
  CHECK(tested >= count / 2);
  CHECK(violations == 0);
  CHECK(sum_normal_error / tested < 0.05);
}

TEST_CASE("level_set: field of a MeshTree box matches the analytic distance", "[geometry][level_set]") {
  const Vector3d b(0.05, 0.03, 0.02);
  const dishload::MeshTree tree = dishload::MeshTree::Build(dishload::MakeBox(2 * b));
  LevelSetConfig config;
  config.voxel_size = 0.004;
  config.padding = 0.012;
  const LevelSetField field = dishload::BuildLevelSet(tree, config);
  const double h = field.voxel_size();
  int node_violations = 0;
  for (int k = 0; k < field.dims().z(); ++k) {
    for (int j = 0; j < field.dims().y(); ++j) {
      for (int i = 0; i < field.dims().x(); ++i) {
        const double exact = BoxSdf(field.node_position(i, j, k), b);
        if (std::abs(field.node_value(i, j, k) - exact) > kFloatEps * std::abs(exact) + 1e-15) ++node_violations;
      }
    }
  }
  CHECK(node_violations == 0);
  // Everywhere: |I f - f| = |sum w_n (f(n) - f(Q))| <= sqrt(3) h since f is 1-Lipschitz. Where the point and
  // all 8 nodes of its cell lie in one affine piece of f (a face slab outside, one pyramid inside), the
  // interpolant is exact up to float rounding, value and gradient.
  dishload::Pcg32 rng(dishload::test::TestSeed(), 8);
  const int count = dishload::test::TestCount(4000);
  int lipschitz_violations = 0, affine_violations = 0, affine_tested = 0;
  for (int q = 0; q < count; ++q) {
    const Vector3d p = PointInBox(field, &rng);
    Vector3d g;
    const double v = field.ValueAndGradient(p, &g);
    const double exact = BoxSdf(p, b);
    if (std::abs(v - exact) > std::sqrt(3.0) * h) ++lipschitz_violations;
    const Eigen::Vector3d f = (p - field.origin()) / h;
    const Eigen::Vector3i cell = f.array().floor().cast<int>().min(field.dims().array() - 2);
    const int piece = BoxPiece(p, b);
    bool one_piece = piece != 0;
    for (int c = 0; c < 8 && one_piece; ++c) {
      const Vector3d n = field.node_position(cell.x() + (c & 1), cell.y() + ((c >> 1) & 1), cell.z() + ((c >> 2) & 1));
      one_piece = BoxPiece(n, b) == piece;
    }
    if (!one_piece) continue;
    ++affine_tested;
    const int axis = (std::abs(piece) - 1) / 2;
    const Vector3d normal = Vector3d::Unit(axis) * (p[axis] > 0.0 ? 1.0 : -1.0);
    if (std::abs(v - exact) > 1e-8 || (g - normal).norm() > 1e-5) ++affine_violations;
  }
  CHECK(lipschitz_violations == 0);
  CHECK(affine_tested >= count / 10);
  CHECK(affine_violations == 0);
}

TEST_CASE("level_set: MeshTree build does not depend on the thread count", "[geometry][level_set]") {
  ThreadCountGuard guard;
  const dishload::MeshTree tree = dishload::MeshTree::Build(dishload::MakeTorus(0.05, 0.015, 48, 16));
  LevelSetConfig config;
  config.resolution = 28;
  omp_set_num_threads(1);
  const LevelSetField one = dishload::BuildLevelSet(tree, config);
  omp_set_num_threads(2);
  const LevelSetField two = dishload::BuildLevelSet(tree, config);
  REQUIRE(one.values().size() == two.values().size());
  CHECK(std::memcmp(one.values().data(), two.values().data(), one.values().size() * sizeof(float)) == 0);
  // The byte-level files are identical too.
  const std::string dir = dishload::test::ScratchDir();
  one.Save(dir + "/level_set_threads_1.dlls");
  two.Save(dir + "/level_set_threads_2.dlls");
  CHECK(ReadBytes(dir + "/level_set_threads_1.dlls") == ReadBytes(dir + "/level_set_threads_2.dlls"));
}

TEST_CASE("level_set: mesh fingerprint sees every change", "[geometry][level_set]") {
  const dishload::TriangleMesh mesh = dishload::MakeBox({0.1, 0.2, 0.3});
  const std::uint64_t base = dishload::CalcMeshFingerprint(mesh);
  CHECK(dishload::CalcMeshFingerprint(dishload::MakeBox({0.1, 0.2, 0.3})) == base);
  dishload::TriangleMesh moved = mesh;
  moved.vertices[3].x() = std::nextafter(moved.vertices[3].x(), 1.0);
  CHECK(dishload::CalcMeshFingerprint(moved) != base);
  dishload::TriangleMesh flipped = mesh;
  std::swap(flipped.triangles[5][0], flipped.triangles[5][1]);
  CHECK(dishload::CalcMeshFingerprint(flipped) != base);
  dishload::TriangleMesh fewer = mesh;
  fewer.triangles.pop_back();
  CHECK(dishload::CalcMeshFingerprint(fewer) != base);
}

TEST_CASE("level_set: LoadOrBuildLevelSet caches by mesh fingerprint and config", "[geometry][level_set]") {
  std::vector<std::string> warnings;
  const dishload::WarningSink previous =
      dishload::SetWarningSink([&](const std::string& message) { warnings.push_back(message); });
  const std::string dir = dishload::test::ScratchDir() + "/level_set_cache";
  std::filesystem::remove_all(dir);
  const std::string path = dir + "/sub/mug.dlls";  // the helper creates the directory
  const dishload::TriangleMesh mesh = dishload::MakeTorus(0.04, 0.01, 32, 12);
  LevelSetConfig config;
  config.resolution = 20;
  bool loaded = true;
  const LevelSetField built = dishload::LoadOrBuildLevelSet(mesh, config, path, &loaded);
  CHECK_FALSE(loaded);
  REQUIRE(std::filesystem::exists(path));
  const std::vector<unsigned char> bytes = ReadBytes(path);

  const LevelSetField cached = dishload::LoadOrBuildLevelSet(mesh, config, path, &loaded);
  CHECK(loaded);
  CHECK(cached.values() == built.values());
  const dishload::MeshTree tree = dishload::MeshTree::Build(mesh);
  dishload::LoadOrBuildLevelSet(tree, config, path, &loaded);
  CHECK(loaded);

  // Another config (max_nodes aside) or another mesh: rebuilt and the file replaced.
  LevelSetConfig bigger_limit = config;
  bigger_limit.max_nodes *= 2;
  dishload::LoadOrBuildLevelSet(mesh, bigger_limit, path, &loaded);
  CHECK(loaded);
  LevelSetConfig finer = config;
  finer.resolution = 24;
  const LevelSetField rebuilt = dishload::LoadOrBuildLevelSet(mesh, finer, path, &loaded);
  CHECK_FALSE(loaded);
  CHECK(rebuilt.dims() != built.dims());
  CHECK(LevelSetField::Load(path).dims() == rebuilt.dims());
  dishload::TriangleMesh moved = mesh;
  moved.vertices[0] += Vector3d(0.0, 0.0, 1e-3);
  dishload::LoadOrBuildLevelSet(moved, finer, path, &loaded);
  CHECK_FALSE(loaded);
  CHECK(LevelSetField::Load(path).source_fingerprint() == dishload::CalcMeshFingerprint(moved));
  CHECK(warnings.empty());

  // A corrupt cache is reported and replaced.
  std::vector<unsigned char> corrupt = bytes;
  corrupt[corrupt.size() / 2] ^= 0x40;
  WriteBytes(path, corrupt);
  const LevelSetField repaired = dishload::LoadOrBuildLevelSet(mesh, config, path, &loaded);
  CHECK_FALSE(loaded);
  REQUIRE(warnings.size() == 1);
  CHECK(warnings[0].find(path) != std::string::npos);
  CHECK(warnings[0].find("checksum") != std::string::npos);
  CHECK(ReadBytes(path) == bytes);
  dishload::SetWarningSink(previous);
}

TEST_CASE("level_set: IsAtLeast never rules out a point whose value is below the distance", "[geometry][level_set]") {
  // Fields of a sphere, clamped to a narrow band and not, queried in and around the grid box: whenever
  // IsAtLeast(p, d) is true, Value(p) >= d (brute force: the full interpolation); and it is true for every
  // point whose distance minus a block diagonal is beyond d (so that it culls what it can).
  dishload::Pcg32 rng(dishload::test::TestSeed());
  const int n = dishload::test::TestCount(200000);
  for (const double band : {0.004, std::numeric_limits<double>::infinity()}) {
    LevelSetConfig config;
    config.voxel_size = 0.003;
    config.padding = 0.01;
    config.narrow_band = band;
    const dishload::LevelSetField field = dishload::BuildLevelSet(
        [](const Eigen::Vector3d& p) { return p.norm() - 0.05; }, Eigen::AlignedBox3d(Eigen::Vector3d::Constant(-0.05), Eigen::Vector3d::Constant(0.05)), config);
    const double block_diag = std::sqrt(3.0) * dishload::kLevelSetBlock * field.voxel_size();
    int wrong = 0, far = 0, culled_far = 0;
    for (int q = 0; q < n; ++q) {
      const Eigen::Vector3d p(rng.Uniform(-0.08, 0.08), rng.Uniform(-0.08, 0.08), rng.Uniform(-0.08, 0.08));
      const double d = rng.Uniform(-0.01, 0.01);
      const double v = field.Value(p);
      const bool at_least = field.IsAtLeast(p, d);
      wrong += at_least && v < d;
      // Every sample of the block that IsAtLeast reads is within block_diag of p's closest box point C
      // (p itself inside the box), so these points must be culled.
      const Eigen::Vector3d c = p.cwiseMax(field.bounds().min()).cwiseMin(field.bounds().max());
      if (std::min(band, c.norm() - 0.05 - block_diag) > d + 1e-9) {
        ++far;
        culled_far += at_least;
      }
    }
    INFO("band " << band << ": " << far << " far points, " << culled_far << " culled");
    CHECK(wrong == 0);
    REQUIRE(far > n / 10);
    CHECK(culled_far == far);
  }
  const dishload::LevelSetField field = dishload::BuildLevelSet(
      [](const Eigen::Vector3d& p) { return p.norm() - 0.05; },
      Eigen::AlignedBox3d(Eigen::Vector3d::Constant(-0.05), Eigen::Vector3d::Constant(0.05)), LevelSetConfig{});
  CHECK_FALSE(field.IsAtLeast(Eigen::Vector3d(std::nan(""), 0.0, 0.0), -1.0));
}

TEST_CASE("level_set: IsAtLeastInBox holds at every point of the box it rules out", "[geometry][level_set]") {
  // Brute force: random boxes in and around a narrow-band sphere field; where IsAtLeastInBox(box, d) is
  // true, the full interpolation at the box's corners and at random points inside is >= d; and it is true
  // for every small box whose closest point to the sphere is farther than d + a block diagonal.
  dishload::Pcg32 rng(dishload::test::TestSeed());
  const int n = dishload::test::TestCount(20000);
  LevelSetConfig config;
  config.voxel_size = 0.003;
  config.padding = 0.01;
  config.narrow_band = 0.004;
  const dishload::LevelSetField field = dishload::BuildLevelSet(
      [](const Eigen::Vector3d& p) { return p.norm() - 0.05; },
      Eigen::AlignedBox3d(Eigen::Vector3d::Constant(-0.05), Eigen::Vector3d::Constant(0.05)), config);
  const double block_diag = std::sqrt(3.0) * dishload::kLevelSetBlock * field.voxel_size();
  int wrong = 0, far = 0, culled_far = 0, culled = 0;
  for (int q = 0; q < n; ++q) {
    const Eigen::Vector3d centre(rng.Uniform(-0.08, 0.08), rng.Uniform(-0.08, 0.08), rng.Uniform(-0.08, 0.08));
    const Eigen::Vector3d half(rng.Uniform(0.0, 0.008), rng.Uniform(0.0, 0.008), rng.Uniform(0.0, 0.008));
    const Eigen::AlignedBox3d box(centre - half, centre + half);
    const double d = rng.Uniform(-0.005, 0.005);
    const bool at_least = field.IsAtLeastInBox(box, d);
    culled += at_least;
    if (at_least) {
      for (int c = 0; c < 8; ++c) wrong += field.Value(box.corner(static_cast<Eigen::AlignedBox3d::CornerType>(c))) < d;
      for (int s = 0; s < 8; ++s) {
        const Eigen::Vector3d p = centre + half.cwiseProduct(Eigen::Vector3d(rng.Uniform(-1.0, 1.0), rng.Uniform(-1.0, 1.0),
                                                                             rng.Uniform(-1.0, 1.0)));
        wrong += field.Value(p) < d;
      }
    }
    // The box clamped to the grid box: every sample read is within block_diag of it.
    const Eigen::AlignedBox3d clamped(box.min().cwiseMax(field.bounds().min()).cwiseMin(field.bounds().max()),
                                      box.max().cwiseMax(field.bounds().min()).cwiseMin(field.bounds().max()));
    const double box_to_sphere = clamped.exteriorDistance(Eigen::Vector3d::Zero());  // 0 if it holds the centre
    // Small boxes whose every point is farther than d + block_diag outside the sphere (or beyond the band).
    if (std::min(0.004, box_to_sphere - 0.05 - block_diag) > d + 1e-9) {
      // Few enough blocks for the default max_blocks (a 16 mm box spans at most 3 blocks of 12 mm per axis).
      ++far;
      culled_far += at_least;
    }
  }
  INFO(far << " far boxes, " << culled_far << " culled; " << culled << " culled in all of " << n);
  CHECK(wrong == 0);
  REQUIRE(far > n / 10);
  CHECK(culled_far == far);
  // Non-finite or empty boxes say nothing.
  CHECK_FALSE(field.IsAtLeastInBox(Eigen::AlignedBox3d(), -1.0));
  CHECK_FALSE(field.IsAtLeastInBox(Eigen::AlignedBox3d(Eigen::Vector3d::Constant(std::nan("")), Eigen::Vector3d::Zero()), -1.0));
  // A box over many blocks is not looked at.
  CHECK_FALSE(field.IsAtLeastInBox(field.bounds(), -1.0, 8));
}
