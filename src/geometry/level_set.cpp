// Level-set grid: layout, parallel sampling of a signed distance callback, trilinear queries and the
// binary file format. The MeshTree-based build and the cache live in level_set_mesh.cpp, so that users
// of the callback build do not pull in the tree.
#include "dishload/geometry/level_set.h"

#include <algorithm>
#include <atomic>
#include <cassert>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <exception>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <limits>
#include <sstream>
#include <utility>

#include "dishload/core/error.h"
#include "dishload/core/file_util.h"

namespace dishload {

namespace {

// ---------------------------------------------------------------------------------------------------
// FNV-1a 64 (Fowler, Noll, Vo): checksum of files and fingerprint of meshes.
constexpr std::uint64_t kFnvOffset = 14695981039346656037ULL;
constexpr std::uint64_t kFnvPrime = 1099511628211ULL;

std::uint64_t Fnv1a(const unsigned char* data, std::size_t n, std::uint64_t h = kFnvOffset) {
  for (std::size_t i = 0; i < n; ++i) {
    h ^= data[i];
    h *= kFnvPrime;
  }
  return h;
}

template <typename T>
std::uint64_t Fnv1aValue(const T& v, std::uint64_t h) {
  unsigned char bytes[sizeof(T)];
  std::memcpy(bytes, &v, sizeof(T));
  return Fnv1a(bytes, sizeof(T), h);
}

// ---------------------------------------------------------------------------------------------------
// Little-endian serialisation, independent of the host's byte order.
constexpr char kMagic[8] = {'D', 'L', 'L', 'E', 'V', 'S', 'E', 'T'};
constexpr std::uint32_t kSampleFloat32 = 1;
constexpr std::size_t kHeaderBytes = 112;
constexpr std::size_t kChecksumBytes = 8;
constexpr int kMaxDim = 1 << 20;

void PutU32(std::vector<unsigned char>* b, std::uint32_t v) {
  for (int k = 0; k < 4; ++k) b->push_back(static_cast<unsigned char>(v >> (8 * k)));
}
void PutU64(std::vector<unsigned char>* b, std::uint64_t v) {
  for (int k = 0; k < 8; ++k) b->push_back(static_cast<unsigned char>(v >> (8 * k)));
}
void PutI32(std::vector<unsigned char>* b, std::int32_t v) { PutU32(b, static_cast<std::uint32_t>(v)); }
void PutF64(std::vector<unsigned char>* b, double v) {
  std::uint64_t u = 0;
  std::memcpy(&u, &v, sizeof(u));
  PutU64(b, u);
}

std::uint32_t GetU32(const unsigned char* p) {
  std::uint32_t v = 0;
  for (int k = 0; k < 4; ++k) v |= static_cast<std::uint32_t>(p[k]) << (8 * k);
  return v;
}
std::uint64_t GetU64(const unsigned char* p) {
  std::uint64_t v = 0;
  for (int k = 0; k < 8; ++k) v |= static_cast<std::uint64_t>(p[k]) << (8 * k);
  return v;
}
std::int32_t GetI32(const unsigned char* p) { return static_cast<std::int32_t>(GetU32(p)); }
double GetF64(const unsigned char* p) {
  const std::uint64_t u = GetU64(p);
  double v = 0.0;
  std::memcpy(&v, &u, sizeof(v));
  return v;
}

std::string Hex(std::uint64_t v) {
  char s[19];
  std::snprintf(s, sizeof(s), "0x%016llx", static_cast<unsigned long long>(v));
  return s;
}

}  // namespace

// -----------------------------------------------------------------------------------------------------
// Construction and queries

LevelSetField::LevelSetField(const Eigen::Vector3d& origin, double voxel_size, const Eigen::Vector3i& dims,
                             std::vector<float> values, std::uint64_t source_fingerprint,
                             const LevelSetConfig& config)
    : origin_(origin),
      voxel_size_(voxel_size),
      dims_(dims),
      values_(std::move(values)),
      source_fingerprint_(source_fingerprint),
      config_(config) {
  DISHLOAD_THROW_UNLESS(origin.allFinite(), "LevelSetField: origin must be finite, got " << origin.transpose());
  DISHLOAD_THROW_UNLESS(voxel_size > 0.0 && std::isfinite(voxel_size),
                        "LevelSetField: voxel size must be positive and finite, got " << voxel_size);
  DISHLOAD_THROW_UNLESS((dims.array() >= 2).all() && (dims.array() <= kMaxDim).all(),
                        "LevelSetField: every dim must be in [2, " << kMaxDim << "], got " << dims.transpose());
  const std::int64_t n = static_cast<std::int64_t>(dims.x()) * dims.y() * dims.z();
  DISHLOAD_THROW_UNLESS(static_cast<std::int64_t>(values_.size()) == n,
                        "LevelSetField: dims " << dims.transpose() << " need " << n << " values, got "
                                               << values_.size());
  for (std::size_t i = 0; i < values_.size(); ++i) {
    DISHLOAD_THROW_UNLESS(std::isfinite(values_[i]), "LevelSetField: value " << i << " is " << values_[i]);
  }
  inv_voxel_size_ = 1.0 / voxel_size_;
  upper_ = origin_ + voxel_size_ * (dims_.array() - 1).cast<double>().matrix();
  // Block b covers cells [b B, b B + B - 1] and so nodes [b B, b B + B] along each axis.
  const int B = kLevelSetBlock;
  const Eigen::Vector3i cells = dims_.array() - 1;
  block_dims_ = (cells.array() + B - 1) / B;
  block_min_.assign(static_cast<std::size_t>(block_dims_.prod()), std::numeric_limits<float>::infinity());
  for (int k = 0; k < dims_.z(); ++k) {
    for (int j = 0; j < dims_.y(); ++j) {
      for (int i = 0; i < dims_.x(); ++i) {
        const float v = values_[Index(i, j, k)];
        // A node on a block boundary belongs to the blocks on both sides.
        const int i0 = std::max(0, (i - 1) / B), i1 = std::min(block_dims_.x() - 1, i / B);
        const int j0 = std::max(0, (j - 1) / B), j1 = std::min(block_dims_.y() - 1, j / B);
        const int k0 = std::max(0, (k - 1) / B), k1 = std::min(block_dims_.z() - 1, k / B);
        for (int bk = k0; bk <= k1; ++bk) {
          for (int bj = j0; bj <= j1; ++bj) {
            for (int bi = i0; bi <= i1; ++bi) {
              float& m = block_min_[bi + static_cast<std::size_t>(block_dims_.x()) * (bj + static_cast<std::size_t>(block_dims_.y()) * bk)];
              m = std::min(m, v);
            }
          }
        }
      }
    }
  }
}

bool LevelSetField::IsAtLeastInBox(const Eigen::AlignedBox3d& box_M, double distance, int max_blocks) const {
  if (!box_M.min().allFinite() || !box_M.max().allFinite() || box_M.isEmpty()) return false;
  // Cells (and so blocks) are monotone in each coordinate, so every point of the box reads a block in this range.
  Eigen::Vector3i lo, hi;
  for (int a = 0; a < 3; ++a) {
    lo[a] = BlockCoordinate(a, box_M.min()[a]);
    hi[a] = BlockCoordinate(a, box_M.max()[a]);
  }
  if (static_cast<std::int64_t>(hi.x() - lo.x() + 1) * (hi.y() - lo.y() + 1) * (hi.z() - lo.z() + 1) > max_blocks) {
    return false;
  }
  const double threshold = distance + 1e-12;
  for (int k = lo.z(); k <= hi.z(); ++k) {
    for (int j = lo.y(); j <= hi.y(); ++j) {
      const float* row = block_min_.data() + static_cast<std::size_t>(block_dims_.x()) *
                                                 (j + static_cast<std::size_t>(block_dims_.y()) * k);
      for (int i = lo.x(); i <= hi.x(); ++i) {
        if (!(static_cast<double>(row[i]) >= threshold)) return false;
      }
    }
  }
  return true;
}

Eigen::Vector3i LevelSetField::CellOf(const Eigen::Vector3d& p_MQ) const {
  Eigen::Vector3i cell;
  for (int a = 0; a < 3; ++a) {
    const double f = (p_MQ[a] - origin_[a]) * inv_voxel_size_;
    // f >= 0 inside the box, so truncation is the floor (no libm call on the hot path).
    const int i = f > 0.0 ? static_cast<int>(f) : 0;
    cell[a] = std::min(i, dims_[a] - 2);
  }
  return cell;
}


bool LevelSetField::Contains(const Eigen::Vector3d& p_MQ) const {
  return (p_MQ.array() >= origin_.array()).all() && (p_MQ.array() <= upper_.array()).all();
}

double LevelSetField::InterpolateInside(const Eigen::Vector3d& p_MQ, Eigen::Vector3d* grad_M) const {
  const Eigen::Vector3i cell = CellOf(p_MQ);
  double t[3];
  for (int a = 0; a < 3; ++a) {
    const double f = (p_MQ[a] - origin_[a]) * inv_voxel_size_;
    t[a] = std::min(std::max(f - cell[a], 0.0), 1.0);
  }
  const std::int64_t sx = 1, sy = dims_.x(), sz = static_cast<std::int64_t>(dims_.x()) * dims_.y();
  const float* c = values_.data() + Index(cell[0], cell[1], cell[2]);
  // c_abc: corner at +a along x, +b along y, +c along z.
  const double c000 = c[0], c100 = c[sx], c010 = c[sy], c110 = c[sy + sx];
  const double c001 = c[sz], c101 = c[sz + sx], c011 = c[sz + sy], c111 = c[sz + sy + sx];
  const double tx = t[0], ty = t[1], tz = t[2];
  // Along x first, then y, then z.
  const double c00 = c000 + tx * (c100 - c000), c10 = c010 + tx * (c110 - c010);
  const double c01 = c001 + tx * (c101 - c001), c11 = c011 + tx * (c111 - c011);
  const double c0 = c00 + ty * (c10 - c00), c1 = c01 + ty * (c11 - c01);
  const double value = c0 + tz * (c1 - c0);
  if (grad_M != nullptr) {
    // Partial derivatives of the trilinear polynomial in (tx, ty, tz), scaled by 1/h.
    const double dx0 = (1.0 - ty) * (c100 - c000) + ty * (c110 - c010);
    const double dx1 = (1.0 - ty) * (c101 - c001) + ty * (c111 - c011);
    const double dy0 = (1.0 - tx) * (c010 - c000) + tx * (c110 - c100);
    const double dy1 = (1.0 - tx) * (c011 - c001) + tx * (c111 - c101);
    (*grad_M)[0] = ((1.0 - tz) * dx0 + tz * dx1) * inv_voxel_size_;
    (*grad_M)[1] = ((1.0 - tz) * dy0 + tz * dy1) * inv_voxel_size_;
    (*grad_M)[2] = (c1 - c0) * inv_voxel_size_;
  }
  return value;
}

double LevelSetField::Value(const Eigen::Vector3d& p_MQ) const {
  if (!p_MQ.allFinite()) return std::numeric_limits<double>::quiet_NaN();
  if (Contains(p_MQ)) return InterpolateInside(p_MQ, nullptr);
  const Eigen::Vector3d p_MC = p_MQ.cwiseMax(origin_).cwiseMin(upper_);
  return InterpolateInside(p_MC, nullptr) + (p_MQ - p_MC).norm();
}

double LevelSetField::ValueAndGradient(const Eigen::Vector3d& p_MQ, Eigen::Vector3d* grad_M) const {
  if (!p_MQ.allFinite()) {
    grad_M->setConstant(std::numeric_limits<double>::quiet_NaN());
    return std::numeric_limits<double>::quiet_NaN();
  }
  if (Contains(p_MQ)) return InterpolateInside(p_MQ, grad_M);
  const Eigen::Vector3d p_MC = p_MQ.cwiseMax(origin_).cwiseMin(upper_);
  const double value = InterpolateInside(p_MC, grad_M);
  const Eigen::Vector3d d = p_MQ - p_MC;  // non-zero: Q is outside
  const double dist = d.norm();
  for (int a = 0; a < 3; ++a) {
    if (d[a] != 0.0) (*grad_M)[a] = 0.0;  // C does not move along a clamped axis
  }
  *grad_M += d / dist;
  return value + dist;
}

Eigen::Vector3d LevelSetField::Gradient(const Eigen::Vector3d& p_MQ) const {
  Eigen::Vector3d g;
  ValueAndGradient(p_MQ, &g);
  return g;
}

namespace {
constexpr Eigen::Index kParallelBatch = 4096;
}

void LevelSetField::Values(const Eigen::Ref<const Eigen::Matrix3Xd>& p_MQ, Eigen::VectorXd* values) const {
  DISHLOAD_THROW_UNLESS(values != nullptr, "LevelSetField::Values: output must not be null");
  const Eigen::Index n = p_MQ.cols();
  values->resize(n);
#pragma omp parallel for schedule(static) if (n >= kParallelBatch)
  for (Eigen::Index q = 0; q < n; ++q) (*values)[q] = Value(p_MQ.col(q));
}

void LevelSetField::ValuesAndGradients(const Eigen::Ref<const Eigen::Matrix3Xd>& p_MQ, Eigen::VectorXd* values,
                                       Eigen::Matrix3Xd* gradients_M) const {
  DISHLOAD_THROW_UNLESS(values != nullptr && gradients_M != nullptr,
                        "LevelSetField::ValuesAndGradients: outputs must not be null");
  const Eigen::Index n = p_MQ.cols();
  values->resize(n);
  gradients_M->resize(3, n);
#pragma omp parallel for schedule(static) if (n >= kParallelBatch)
  for (Eigen::Index q = 0; q < n; ++q) {
    Eigen::Vector3d g;
    (*values)[q] = ValueAndGradient(p_MQ.col(q), &g);
    gradients_M->col(q) = g;
  }
}

// -----------------------------------------------------------------------------------------------------
// Building

void CalcLevelSetGrid(const Eigen::AlignedBox3d& source_bounds, const LevelSetConfig& config,
                      Eigen::Vector3d* origin, double* voxel_size, Eigen::Vector3i* dims) {
  const LevelSetConfig& c = config;
  DISHLOAD_THROW_UNLESS(std::isfinite(c.voxel_size) && c.voxel_size >= 0.0,
                        "LevelSetConfig: voxel_size must be > 0 (or 0 to use resolution), got " << c.voxel_size);
  DISHLOAD_THROW_UNLESS(c.resolution >= 1, "LevelSetConfig: resolution must be >= 1, got " << c.resolution);
  DISHLOAD_THROW_UNLESS(std::isfinite(c.padding) && c.padding >= 0.0,
                        "LevelSetConfig: padding must be finite and >= 0, got " << c.padding);
  DISHLOAD_THROW_UNLESS(c.narrow_band > 0.0, "LevelSetConfig: narrow_band must be > 0 (infinity for none), got "
                                                 << c.narrow_band);
  DISHLOAD_THROW_UNLESS(c.max_nodes >= 8, "LevelSetConfig: max_nodes must be >= 8, got " << c.max_nodes);
  DISHLOAD_THROW_UNLESS(!source_bounds.isEmpty() && source_bounds.min().allFinite() && source_bounds.max().allFinite(),
                        "BuildLevelSet: source bounds must be finite and non-empty, got min "
                            << source_bounds.min().transpose() << ", max " << source_bounds.max().transpose());
  const Eigen::Vector3d lo = source_bounds.min().array() - c.padding;
  const Eigen::Vector3d hi = source_bounds.max().array() + c.padding;
  const Eigen::Vector3d extent = hi - lo;
  const double longest = extent.maxCoeff();
  DISHLOAD_THROW_UNLESS(longest > 0.0, "BuildLevelSet: the padded bounds have zero extent (bounds "
                                           << source_bounds.min().transpose() << " .. "
                                           << source_bounds.max().transpose() << ", padding " << c.padding << ")");
  const double h = c.voxel_size > 0.0 ? c.voxel_size : longest / c.resolution;
  Eigen::Vector3d voxels;
  double nodes = 1.0;
  for (int a = 0; a < 3; ++a) {
    // The tolerance keeps extent = resolution * h from rounding up to resolution + 1 voxels.
    voxels[a] = std::max(1.0, std::ceil(extent[a] / h * (1.0 - 1e-12)));
    nodes *= voxels[a] + 1.0;
  }
  DISHLOAD_THROW_UNLESS(voxels.maxCoeff() + 1.0 <= kMaxDim && nodes <= static_cast<double>(c.max_nodes),
                        "BuildLevelSet: voxel size " << h << " over padded extent " << extent.transpose()
                                                     << " needs " << (voxels.array() + 1.0).transpose() << " = "
                                                     << nodes << " nodes, more than max_nodes = " << c.max_nodes
                                                     << " (or " << kMaxDim << " along one axis)");
  *voxel_size = h;
  *dims = (voxels.array() + 1.0).cast<int>();
  *origin = 0.5 * (lo + hi) - 0.5 * h * voxels;
}

LevelSetField BuildLevelSet(const SignedDistanceFunction& signed_distance, const Eigen::AlignedBox3d& source_bounds,
                            const LevelSetConfig& config, std::uint64_t source_fingerprint) {
  DISHLOAD_THROW_UNLESS(static_cast<bool>(signed_distance), "BuildLevelSet: the signed distance function is empty");
  Eigen::Vector3d origin;
  double h = 0.0;
  Eigen::Vector3i dims;
  CalcLevelSetGrid(source_bounds, config, &origin, &h, &dims);
  const std::int64_t nx = dims.x(), ny = dims.y(), nz = dims.z();
  std::vector<float> values(static_cast<std::size_t>(nx * ny * nz));

  // Blocks of kB^3 nodes partition the nodes; each block is written by one thread and each sample depends
  // only on its node's position, so the result is the same for any thread count and schedule.
  constexpr int kB = 8;
  const std::int64_t bx = (nx + kB - 1) / kB, by = (ny + kB - 1) / kB, bz = (nz + kB - 1) / kB;
  const std::int64_t num_blocks = bx * by * bz;
  const double band = config.narrow_band;
  const bool banded = std::isfinite(band);
  std::atomic<bool> failed{false};
  std::exception_ptr error;

#pragma omp parallel for schedule(dynamic, 1)
  for (std::int64_t b = 0; b < num_blocks; ++b) {
    if (failed.load(std::memory_order_relaxed)) continue;
    try {
      const std::int64_t i0 = (b % bx) * kB, j0 = ((b / bx) % by) * kB, k0 = (b / (bx * by)) * kB;
      const std::int64_t i1 = std::min(i0 + kB, nx), j1 = std::min(j0 + kB, ny), k1 = std::min(k0 + kB, nz);
      if (banded) {
        // 1-Lipschitz: every node of the block is within `radius` of the block centre.
        const Eigen::Vector3d n0(i0, j0, k0), n1(i1 - 1, j1 - 1, k1 - 1);
        const Eigen::Vector3d p_MB = origin + h * 0.5 * (n0 + n1);
        const double radius = 0.5 * h * (n1 - n0).norm();
        const double d = signed_distance(p_MB);
        if (std::abs(d) - radius >= band) {
          const float fill = static_cast<float>(std::copysign(band, d));
          for (std::int64_t k = k0; k < k1; ++k)
            for (std::int64_t j = j0; j < j1; ++j)
              for (std::int64_t i = i0; i < i1; ++i) values[i + nx * (j + ny * k)] = fill;
          continue;
        }
      }
      for (std::int64_t k = k0; k < k1; ++k) {
        for (std::int64_t j = j0; j < j1; ++j) {
          for (std::int64_t i = i0; i < i1; ++i) {
            double d = signed_distance(origin + h * Eigen::Vector3d(i, j, k));
            if (banded) d = std::min(std::max(d, -band), band);  // NaN stays NaN and is reported below
            values[i + nx * (j + ny * k)] = static_cast<float>(d);
          }
        }
      }
    } catch (...) {
#pragma omp critical(dishload_level_set_error)
      {
        if (!error) error = std::current_exception();
      }
      failed.store(true, std::memory_order_relaxed);
    }
  }
  if (error) std::rethrow_exception(error);
  for (std::size_t n = 0; n < values.size(); ++n) {
    if (!std::isfinite(values[n])) {
      const std::int64_t i = static_cast<std::int64_t>(n) % nx, j = (static_cast<std::int64_t>(n) / nx) % ny,
                         k = static_cast<std::int64_t>(n) / (nx * ny);
      DISHLOAD_THROW_UNLESS(false, "BuildLevelSet: the signed distance at node ("
                                       << i << ", " << j << ", " << k << "), p_MQ = "
                                       << (origin + h * Eigen::Vector3d(i, j, k)).transpose() << ", is "
                                       << values[n] << " (not finite as a float)");
    }
  }
  return LevelSetField(origin, h, dims, std::move(values), source_fingerprint, config);
}

std::uint64_t CalcMeshFingerprint(const TriangleMesh& mesh) {
  std::uint64_t h = kFnvOffset;
  h = Fnv1aValue(static_cast<std::uint64_t>(mesh.vertices.size()), h);
  h = Fnv1aValue(static_cast<std::uint64_t>(mesh.triangles.size()), h);
  for (const Eigen::Vector3d& v : mesh.vertices) {
    for (int a = 0; a < 3; ++a) h = Fnv1aValue(v[a] == 0.0 ? 0.0 : v[a], h);  // -0 and +0 alike
  }
  for (const Eigen::Vector3i& t : mesh.triangles) {
    for (int a = 0; a < 3; ++a) h = Fnv1aValue(static_cast<std::int32_t>(t[a]), h);
  }
  return h;
}

bool SameLevelSetConfig(const LevelSetConfig& a, const LevelSetConfig& b) {
  return a.voxel_size == b.voxel_size && a.resolution == b.resolution && a.padding == b.padding &&
         a.narrow_band == b.narrow_band;
}

// -----------------------------------------------------------------------------------------------------
// Files

void LevelSetField::Save(const std::string& path) const {
  std::vector<unsigned char> buf;
  buf.reserve(kHeaderBytes + 4 * values_.size() + kChecksumBytes);
  buf.insert(buf.end(), std::begin(kMagic), std::end(kMagic));
  PutU32(&buf, kLevelSetFileVersion);
  PutU32(&buf, kSampleFloat32);
  for (int a = 0; a < 3; ++a) PutI32(&buf, dims_[a]);
  PutU32(&buf, 0);
  for (int a = 0; a < 3; ++a) PutF64(&buf, origin_[a]);
  PutF64(&buf, voxel_size_);
  PutU64(&buf, source_fingerprint_);
  PutF64(&buf, config_.voxel_size);
  PutF64(&buf, config_.padding);
  PutF64(&buf, config_.narrow_band);
  PutU64(&buf, static_cast<std::uint64_t>(config_.max_nodes));
  PutI32(&buf, config_.resolution);
  PutU32(&buf, 0);
  assert(buf.size() == kHeaderBytes);
  for (const float v : values_) {
    std::uint32_t u = 0;
    std::memcpy(&u, &v, sizeof(u));
    PutU32(&buf, u);
  }
  PutU64(&buf, Fnv1a(buf.data(), buf.size()));

  WriteFileAtomically(path, std::string(buf.begin(), buf.end()));
}

LevelSetField LevelSetField::Load(const std::string& path) {
  std::error_code ec;
  if (!std::filesystem::exists(path, ec)) throw FileError(path, "level-set file does not exist");
  std::ifstream in(path, std::ios::binary);
  if (!in) throw FileError(path, std::string("cannot open level-set file: ") + std::strerror(errno));
  const std::uintmax_t size = std::filesystem::file_size(path, ec);
  if (ec) throw FileError(path, "cannot get the size of the level-set file: " + ec.message());

  // The header first, so that a wrong or damaged file is rejected before its data is read.
  std::vector<unsigned char> buf(std::min<std::uintmax_t>(size, kHeaderBytes));
  in.read(reinterpret_cast<char*>(buf.data()), static_cast<std::streamsize>(buf.size()));
  if (!in) throw FileError(path, "reading the level-set header failed");
  if (size < sizeof(kMagic) || std::memcmp(buf.data(), kMagic, sizeof(kMagic)) != 0) {
    throw FileError(path, size < sizeof(kMagic) ? "truncated: " + std::to_string(size) + " bytes, not even the magic"
                                                : std::string("not a level-set file (wrong magic, expected DLLEVSET)"));
  }
  if (size < kHeaderBytes + kChecksumBytes) {
    throw FileError(path, "truncated: " + std::to_string(size) + " bytes, shorter than the " +
                              std::to_string(kHeaderBytes + kChecksumBytes) + "-byte header and checksum");
  }
  const std::uint32_t version = GetU32(buf.data() + 8);
  if (version != kLevelSetFileVersion) {
    throw FileError(path, "level-set format version " + std::to_string(version) + ", this build reads version " +
                              std::to_string(kLevelSetFileVersion));
  }
  const std::uint32_t type = GetU32(buf.data() + 12);
  if (type != kSampleFloat32) throw FileError(path, "unsupported sample type " + std::to_string(type));
  const Eigen::Vector3i dims(GetI32(buf.data() + 16), GetI32(buf.data() + 20), GetI32(buf.data() + 24));
  if ((dims.array() < 2).any() || (dims.array() > kMaxDim).any()) {
    std::ostringstream os;
    os << "implausible dims " << dims.transpose() << " (corrupt header)";
    throw FileError(path, os.str());
  }
  const std::size_t n = static_cast<std::size_t>(dims.x()) * dims.y() * dims.z();
  const std::uintmax_t expected = kHeaderBytes + 4 * static_cast<std::uintmax_t>(n) + kChecksumBytes;
  if (size != expected) {
    throw FileError(path, std::string(size < expected ? "truncated" : "trailing bytes") + ": dims " +
                              std::to_string(dims.x()) + " x " + std::to_string(dims.y()) + " x " +
                              std::to_string(dims.z()) + " need " + std::to_string(expected) + " bytes, the file has " +
                              std::to_string(size));
  }
  buf.resize(static_cast<std::size_t>(size));
  in.read(reinterpret_cast<char*>(buf.data() + kHeaderBytes), static_cast<std::streamsize>(size - kHeaderBytes));
  if (!in) throw FileError(path, "reading the level-set data failed (file changed while reading?)");
  const unsigned char* p = buf.data();
  const std::uint64_t stored = GetU64(p + size - kChecksumBytes);
  const std::uint64_t computed = Fnv1a(p, size - kChecksumBytes);
  if (stored != computed) {
    throw FileError(path, "checksum mismatch (stored " + Hex(stored) + ", computed " + Hex(computed) +
                              "): the file is corrupt");
  }
  const Eigen::Vector3d origin(GetF64(p + 32), GetF64(p + 40), GetF64(p + 48));
  const double voxel_size = GetF64(p + 56);
  const std::uint64_t fingerprint = GetU64(p + 64);
  LevelSetConfig config;
  config.voxel_size = GetF64(p + 72);
  config.padding = GetF64(p + 80);
  config.narrow_band = GetF64(p + 88);
  config.max_nodes = static_cast<std::int64_t>(GetU64(p + 96));
  config.resolution = GetI32(p + 104);
  std::vector<float> values(n);
  for (std::size_t i = 0; i < n; ++i) {
    const std::uint32_t u = GetU32(p + kHeaderBytes + 4 * i);
    std::memcpy(&values[i], &u, sizeof(u));
  }
  try {
    return LevelSetField(origin, voxel_size, dims, std::move(values), fingerprint, config);
  } catch (const InvalidInput& e) {
    throw FileError(path, std::string("invalid contents: ") + e.what());
  }
}

}  // namespace dishload
