#pragma once
/// @file
/// A small, portable, seeded random generator (PCG32, O'Neill 2014) with distributions whose output is
/// the same on every platform and standard library (std:: distributions are not). Use it everywhere,
/// tests included; never rand() or an unseeded engine.

#include <cmath>
#include <cstdint>

#include <Eigen/Core>
#include <Eigen/Geometry>

namespace dishload {

class Pcg32 {
 public:
  /// @param seed  the state seed. @param stream  selects one of 2^63 independent streams.
  explicit Pcg32(std::uint64_t seed = 0x853c49e6748fea9bULL, std::uint64_t stream = 0xda3e39cb94b95bdbULL) {
    Seed(seed, stream);
  }
  void Seed(std::uint64_t seed, std::uint64_t stream = 0xda3e39cb94b95bdbULL) {
    state_ = 0U;
    inc_ = (stream << 1u) | 1u;
    Next();
    state_ += seed;
    Next();
  }
  /// Uniform 32-bit integer.
  std::uint32_t Next() {
    const std::uint64_t old = state_;
    state_ = old * 6364136223846793005ULL + inc_;
    const auto xorshifted = static_cast<std::uint32_t>(((old >> 18u) ^ old) >> 27u);
    const auto rot = static_cast<std::uint32_t>(old >> 59u);
    return (xorshifted >> rot) | (xorshifted << ((~rot + 1u) & 31u));
  }
  /// Uniform double in [0, 1) with 53 random bits.
  double Uniform() {
    const std::uint64_t hi = Next() >> 5;  // 27 bits
    const std::uint64_t lo = Next() >> 6;  // 26 bits
    return static_cast<double>((hi << 26) | lo) * (1.0 / 9007199254740992.0);
  }
  /// Uniform double in [a, b).
  double Uniform(double a, double b) { return a + (b - a) * Uniform(); }
  /// Uniform integer in [0, n), n > 0 (Lemire's rejection method, unbiased).
  std::uint32_t Below(std::uint32_t n) {
    std::uint64_t m = static_cast<std::uint64_t>(Next()) * n;
    auto l = static_cast<std::uint32_t>(m);
    if (l < n) {
      const std::uint32_t t = (~n + 1u) % n;
      while (l < t) {
        m = static_cast<std::uint64_t>(Next()) * n;
        l = static_cast<std::uint32_t>(m);
      }
    }
    return static_cast<std::uint32_t>(m >> 32);
  }
  /// Standard normal deviate (Box-Muller, no cached second value so the stream stays simple).
  double Normal() {
    double u1 = Uniform();
    while (u1 <= 0.0) u1 = Uniform();
    const double u2 = Uniform();
    return std::sqrt(-2.0 * std::log(u1)) * std::cos(2.0 * M_PI * u2);
  }
  double Normal(double mean, double stddev) { return mean + stddev * Normal(); }
  /// Uniform point in the axis-aligned box [lo, hi].
  Eigen::Vector3d UniformInBox(const Eigen::Vector3d& lo, const Eigen::Vector3d& hi) {
    return {Uniform(lo.x(), hi.x()), Uniform(lo.y(), hi.y()), Uniform(lo.z(), hi.z())};
  }
  /// Uniform unit vector on S^2.
  Eigen::Vector3d UnitVector() {
    const double z = Uniform(-1.0, 1.0);
    const double phi = Uniform(0.0, 2.0 * M_PI);
    const double r = std::sqrt(std::max(0.0, 1.0 - z * z));
    return {r * std::cos(phi), r * std::sin(phi), z};
  }
  /// Uniform random rotation (Shoemake's method).
  Eigen::Quaterniond Rotation() {
    const double u1 = Uniform(), u2 = Uniform(0.0, 2.0 * M_PI), u3 = Uniform(0.0, 2.0 * M_PI);
    const double a = std::sqrt(1.0 - u1), b = std::sqrt(u1);
    return Eigen::Quaterniond(b * std::cos(u3), a * std::sin(u2), a * std::cos(u2), b * std::sin(u3));
  }

 private:
  std::uint64_t state_{};
  std::uint64_t inc_{};
};

}  // namespace dishload
