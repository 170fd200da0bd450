#pragma once
/// @file
/// Voxel level-set (signed distance) fields: samples of a signed distance function psi at the corners of a
/// regular grid in the mesh frame M, interpolated trilinearly. Built for the database matcher (scaled
/// rigid ICP minimising sum psi(s R p + t)^2 over scan points needs fast value + gradient) and usable by
/// body-body contacts.
///
/// Precision: samples are stored as 32-bit floats. A float keeps 24 bits of mantissa, so a stored
/// distance d carries an absolute error <= 2^-24 |d| (6e-9 m for d = 0.1 m), far below the trilinear
/// interpolation error (up to 3 h^2 / (8 r) near a surface of curvature radius r, 3.8e-6 m for h = 1 mm,
/// r = 0.1 m); the finite-difference gradient picks up <= 2^-23 max|d| / h from it (6e-5 for d = 0.5 m,
/// h = 1 mm). Storing doubles would double the memory and the file (a 128^3 grid: 8.6 MB as float,
/// 17 MB as double) and the cache traffic of every query for no usable accuracy. Queries compute in
/// double.
///
/// ### Accuracy
/// Where psi is C^2 over a cell, |I psi - psi| <= h^2 / 8 (max|psi_xx| + max|psi_yy| + max|psi_zz|) (the
/// tensor-product bound; 3 h^2 / (8 r_min) for the distance to a sphere, r_min the least distance from
/// its centre over the cell) and the gradient is off by <= sqrt(3) h max|Hessian| per component (3 h / r
/// in norm for a sphere). Across edges, corners and medial surfaces of the shape, where psi has kinks,
/// only the Lipschitz bound |I psi - psi| <= sqrt(3) h holds. Measured (bench_level_set): a sphere of
/// radius 0.1 m has a worst error of 750, 187, 47, 12 um at h = 15, 7.5, 3.75, 1.875 mm (0.5 to 0.65 of
/// the bound).
///
/// ### Grid layout
/// Nodes (i, j, k), 0 <= i < dims.x() etc., sit at p_MN = origin + h (i, j, k); node (i, j, k) is
/// values()[i + dims.x() * (j + dims.y() * k)]. The grid box is [origin, origin + h (dims - 1)].
///
/// ### Outside the grid box
/// A query Q outside the box is clamped to its closest box point C and answered with
/// psi(C) + |p_MQ - C|, which is continuous across the box, grows like the distance to the box (so an
/// optimiser is pulled back), and by the 1-Lipschitz property of a distance is an upper bound of the
/// true value up to the interpolation error. Its gradient is the exact derivative of that extension:
/// the in-box gradient with the clamped axes zeroed, plus the unit vector (p_MQ - C)/|p_MQ - C|.

#include <cstdint>
#include <functional>
#include <limits>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "dishload/geometry/triangle_mesh.h"

namespace dishload {

class MeshTree;  // dishload/geometry/mesh_tree.h

/// How to lay out a level-set grid around the bounds of its source.
struct LevelSetConfig {
  /// Edge length h of a voxel, metres. > 0: use it; 0: derive it from `resolution`. Negative, NaN or
  /// infinite is an error.
  double voxel_size = 0.0;
  /// Number of voxels along the longest axis of the padded bounds when voxel_size == 0 (>= 1).
  int resolution = 64;
  /// Added on every side of the source bounds, metres (>= 0). Make it a few voxels at least, so that the
  /// zero level set is not near the box faces where the outside extension starts.
  double padding = 0.01;
  /// If finite (> 0), samples are clamped to [-narrow_band, narrow_band] and whole 8^3-node blocks whose
  /// centre is farther than narrow_band + the block's half diagonal from the surface are filled with
  /// +-narrow_band without evaluating the source (exact by the 1-Lipschitz property), which speeds up
  /// the build. The gradient is zero where the field is clamped. Infinity (default): no band.
  double narrow_band = std::numeric_limits<double>::infinity();
  /// Upper bound on the number of grid nodes; more is an error (guards against a typo in voxel_size).
  /// The default is 2^26 nodes = 256 MiB of floats.
  std::int64_t max_nodes = std::int64_t{1} << 26;
};

/// A signed distance function in M (negative inside). Must be thread-safe: the build calls it from
/// several OpenMP threads at once (once per node, and once per block centre with a narrow band), and
/// must return the same value for the same point
/// whatever the thread, so that the field does not depend on the thread count.
using SignedDistanceFunction = std::function<double(const Eigen::Vector3d& p_MQ)>;

/// Cells per block edge of the coarse grid of block minima behind LevelSetField::IsAtLeast.
inline constexpr int kLevelSetBlock = 4;

/// A sampled signed distance field on a regular grid in the mesh frame M. A value type (copyable,
/// movable); all queries are const and thread-safe.
class LevelSetField {
 public:
  /// Wraps existing samples. Throws InvalidInput unless every dims entry is >= 2, voxel_size > 0 and
  /// finite, origin finite, values.size() == dims.prod() and every value finite.
  /// @param origin     p_MO, position of node (0, 0, 0) in M.
  /// @param values     dims.prod() samples, x fastest (see the grid layout above).
  /// @param source_fingerprint  identifies the source (CalcMeshFingerprint for a mesh; 0 if unknown).
  /// @param config     the config the grid was laid out with (kept for the cache check).
  LevelSetField(const Eigen::Vector3d& origin, double voxel_size, const Eigen::Vector3i& dims,
                std::vector<float> values, std::uint64_t source_fingerprint = 0,
                const LevelSetConfig& config = {});

  // ---------------------------------------------------------------------------------------------------
  /// @name Queries (trilinear; the gradient is the analytic derivative of the interpolant)
  /// @{

  /// Interpolated signed distance at p_MQ (metres); see the file comment for points outside the box.
  double Value(const Eigen::Vector3d& p_MQ) const;
  /// Gradient of Value at p_MQ, expressed in M. On a cell face, where the interpolant is only
  /// continuous, the one-sided derivative of the cell with the larger index is returned (of the last cell
  /// on the upper box face).
  Eigen::Vector3d Gradient(const Eigen::Vector3d& p_MQ) const;
  /// Value and gradient together (one cell look-up). `grad_M` must not be null.
  double ValueAndGradient(const Eigen::Vector3d& p_MQ, Eigen::Vector3d* grad_M) const;

  /// Batch queries. @param p_MQ  3 x #Q query points in M. @param values  #Q values (resized).
  /// Runs OpenMP-parallel for large batches; each result equals the single-point query bit for bit.
  void Values(const Eigen::Ref<const Eigen::Matrix3Xd>& p_MQ, Eigen::VectorXd* values) const;
  /// @param gradients_M  3 x #Q gradients (resized); both outputs must not be null.
  void ValuesAndGradients(const Eigen::Ref<const Eigen::Matrix3Xd>& p_MQ, Eigen::VectorXd* values,
                          Eigen::Matrix3Xd* gradients_M) const;

  /// The same test for a whole box in M: true only if Value >= distance (up to 1e-12 m) at every point of
  /// `box_M`; false says nothing (and is returned without looking when the box spans more than
  /// `max_blocks` blocks). For culling groups of query points, such as the nodes of a cloud tree.
  bool IsAtLeastInBox(const Eigen::AlignedBox3d& box_M, double distance, int max_blocks = 64) const;

  /// Whether p_MQ is inside or on the grid box (where the field is a pure interpolant).
  bool Contains(const Eigen::Vector3d& p_MQ) const;

  /// A cheap conservative test for culling: true only if Value(p_MQ) >= distance (up to 1e-12 m of
  /// rounding); false says nothing. It reads one entry of a coarse grid of block minima (blocks of
  /// kLevelSetBlock^3 cells, a few hundred kB where the field is megabytes) instead of the eight corner
  /// samples, so that a caller can skip the many query points far from the surface (a container's points
  /// inside the bounding box of a cup, say) before the full interpolation. False for a non-finite point.
  bool IsAtLeast(const Eigen::Vector3d& p_MQ, double distance) const {
    // Outside the box, Value is the clamped point's value plus its distance to the box, so the clamped
    // point's block minimum still bounds it from below. The trilinear value is a convex combination of
    // its cell's 8 samples, all in the block.
    const std::int64_t b = BlockIndex(p_MQ);
    return b >= 0 && static_cast<double>(block_min_[static_cast<std::size_t>(b)]) - 1e-12 >= distance;
  }
  /// @}

  // ---------------------------------------------------------------------------------------------------
  /// @name Accessors
  /// @{
  const Eigen::Vector3d& origin() const { return origin_; }  ///< p_MO, node (0, 0, 0)
  double voxel_size() const { return voxel_size_; }           ///< h, metres
  const Eigen::Vector3i& dims() const { return dims_; }       ///< number of nodes along x, y, z
  std::int64_t num_nodes() const { return static_cast<std::int64_t>(values_.size()); }
  /// The grid box [origin, origin + h (dims - 1)] in M.
  Eigen::AlignedBox3d bounds() const { return Eigen::AlignedBox3d(origin_, upper_); }
  const std::vector<float>& values() const { return values_; }  ///< dims.prod() samples, x fastest
  float node_value(int i, int j, int k) const { return values_[Index(i, j, k)]; }
  Eigen::Vector3d node_position(int i, int j, int k) const {
    return origin_ + voxel_size_ * Eigen::Vector3d(i, j, k);
  }
  std::uint64_t source_fingerprint() const { return source_fingerprint_; }
  const LevelSetConfig& config() const { return config_; }
  /// @}

  // ---------------------------------------------------------------------------------------------------
  /// @name Files
  /// Binary format, version kLevelSetFileVersion, little-endian: magic "DLLEVSET", u32 version,
  /// u32 sample type (1 = float32), i32 dims[3], u32 reserved, f64 origin[3], f64 voxel size,
  /// u64 source fingerprint, the config (f64 voxel_size, f64 padding, f64 narrow_band, i64 max_nodes,
  /// i32 resolution, u32 reserved), then dims.prod() float32 samples, then a u64 FNV-1a 64 checksum of
  /// every byte before it.
  /// @{

  /// Writes the field atomically: to a temporary file in the same directory, flushed, then renamed over
  /// `path`, so a reader never sees a half-written file. Throws FileError naming the path on failure.
  void Save(const std::string& path) const;

  /// Reads a file written by Save. Throws FileError naming the path when the file is missing or
  /// unreadable, has the wrong magic, another format version, is truncated (or has trailing bytes),
  /// holds implausible dims or voxel size, or fails its checksum.
  static LevelSetField Load(const std::string& path);
  /// @}

 private:
  std::int64_t Index(int i, int j, int k) const {
    return i + static_cast<std::int64_t>(dims_.x()) * (j + static_cast<std::int64_t>(dims_.y()) * k);
  }
  // Trilinear value and gradient at a point inside (or on) the grid box.
  double InterpolateInside(const Eigen::Vector3d& p_MQ, Eigen::Vector3d* grad_M) const;

  // Cell indices of the cell InterpolateInside reads for a point inside (or on) the grid box.
  Eigen::Vector3i CellOf(const Eigen::Vector3d& p_MQ) const;
  // Block coordinate along axis a of the cell that InterpolateInside reads for coordinate x, clamped to the box.
  int BlockCoordinate(int a, double x) const {
    const double f = (x - origin_[a]) * inv_voxel_size_;
    const int cell = f > 0.0 ? (f < dims_[a] - 2 ? static_cast<int>(f) : dims_[a] - 2) : 0;
    return cell / kLevelSetBlock;
  }
  // Index into block_min_ of the block holding the cell that InterpolateInside reads for p_MQ clamped to
  // the grid box; -1 for a non-finite point.
  std::int64_t BlockIndex(const Eigen::Vector3d& p_MQ) const {
    if (p_MQ.hasNaN()) return -1;
    // Truncation is the floor for f >= 0; the clamp matches CellOf for points outside the box.
    return BlockCoordinate(0, p_MQ.x()) +
           static_cast<std::int64_t>(block_dims_.x()) *
               (BlockCoordinate(1, p_MQ.y()) + static_cast<std::int64_t>(block_dims_.y()) * BlockCoordinate(2, p_MQ.z()));
  }

  Eigen::Vector3d origin_{Eigen::Vector3d::Zero()};
  Eigen::Vector3d upper_{Eigen::Vector3d::Zero()};
  double voxel_size_{0.0};
  double inv_voxel_size_{0.0};
  Eigen::Vector3i dims_{Eigen::Vector3i::Zero()};
  std::vector<float> values_;
  // Minimum sample over the nodes of each block of kLevelSetBlock^3 cells (their corners included), x
  // fastest, block_dims_ blocks along each axis; derived from values_ on construction.
  Eigen::Vector3i block_dims_{Eigen::Vector3i::Zero()};
  std::vector<float> block_min_;
  std::uint64_t source_fingerprint_{0};
  LevelSetConfig config_;
};

/// Current version of the level-set file format.
inline constexpr std::uint32_t kLevelSetFileVersion = 1;

// -----------------------------------------------------------------------------------------------------
/// @name Building
/// @{

/// The grid a config lays out around `source_bounds` (in M): padded by config.padding on every side,
/// voxel size from the config, voxel counts rounded up so the padded box is covered, centred on it.
/// Throws InvalidInput (printing the values) on a nonsense config or bounds (empty, inverted, NaN) or
/// when the grid would exceed config.max_nodes.
void CalcLevelSetGrid(const Eigen::AlignedBox3d& source_bounds, const LevelSetConfig& config,
                      Eigen::Vector3d* origin, double* voxel_size, Eigen::Vector3i* dims);

/// Samples any signed distance function on the grid CalcLevelSetGrid lays out around `source_bounds`,
/// OpenMP-parallel over blocks of nodes. Deterministic: each node's sample depends only on its position,
/// never on the thread count or schedule. Throws InvalidInput for a bad config or a non-finite sample;
/// an exception thrown by `signed_distance` is rethrown.
LevelSetField BuildLevelSet(const SignedDistanceFunction& signed_distance, const Eigen::AlignedBox3d& source_bounds,
                            const LevelSetConfig& config = {}, std::uint64_t source_fingerprint = 0);

/// Samples the exact MeshTree::SignedDistance of the tree's mesh around the mesh's bounds; the field
/// carries CalcMeshFingerprint(tree.mesh()). The sign needs a closed mesh (see MeshTree).
LevelSetField BuildLevelSet(const MeshTree& tree, const LevelSetConfig& config = {});

/// FNV-1a 64 over the vertex and triangle counts and the raw bytes of every vertex coordinate and index:
/// any change to the mesh (a moved vertex, a flipped triangle) changes it with overwhelming probability.
std::uint64_t CalcMeshFingerprint(const TriangleMesh& mesh);
/// @}

// -----------------------------------------------------------------------------------------------------
/// @name Cache
/// @{

/// Loads `cache_path` if it exists, is a valid level-set file, carries the mesh's fingerprint and was
/// built with a config SameLevelSetConfig to `config`; otherwise builds the field from the tree, saves
/// it (atomically) to `cache_path` and returns it. A corrupt cache file is reported with Warn() and
/// replaced; a stale one (other mesh or config) is replaced silently. Save errors throw FileError.
/// @param loaded_from_cache  if not null, set to whether the field came from the file.
LevelSetField LoadOrBuildLevelSet(const MeshTree& tree, const LevelSetConfig& config, const std::string& cache_path,
                                  bool* loaded_from_cache = nullptr);

/// The same from a mesh: the MeshTree is only built when the cache misses.
LevelSetField LoadOrBuildLevelSet(const TriangleMesh& mesh, const LevelSetConfig& config,
                                  const std::string& cache_path, bool* loaded_from_cache = nullptr);

/// Whether two configs lay out and sample the same grid: equal in every field but max_nodes (a guard that
/// does not change the result). This is what the cache compares.
bool SameLevelSetConfig(const LevelSetConfig& a, const LevelSetConfig& b);
/// @}

}  // namespace dishload
