#pragma once
/// @file
/// Database matching (paper section IV.A): the distance of a partial scan Omega to a database object Phi,
///   D(Omega, Phi) = min over s, R, t of  sum_i psi_Phi(s R p_i + t)^2,
/// found by a scaled rigid ICP against the object's level-set field psi_Phi, and the closest object
///   C(Omega) = argmin over Phi of D(Omega, Phi).
///
/// ### Frames
/// Scan points p_S are in the scan frame S (the world frame of the sensor's cloud). The object frame M is
/// the frame of the level-set field (the mesh frame). A pose (s, R_MS, p_MS) maps a scan point into M:
/// p_M = s R_MS p_S + p_MS.
///
/// ### Residual and its normalisation across objects
/// The optimiser minimises sum_i rho(r_i^2) with r_i = psi(s R p_i + t) / s, the level-set value divided by
/// the scale. psi is a distance in M; dividing by s expresses it in scan units (metres of the scan), so
/// r_i is, to first order, the distance of scan point i to the object surface scaled into the scan. This
/// matters twice: (1) the raw sum of psi^2 is not scale invariant: shrinking the scan (s -> 0) onto one
/// surface point drives it to zero, whereas r_i stays the scan's own extent; (2) across objects, a small
/// object scaled up (s > 1) would otherwise pay s^2 times its scan-unit error and a large object scaled
/// down would be favoured. Objects are therefore ranked by `mean_sq_residual` = (1/N) sum_i r_i^2 (scan
/// units, m^2), the paper's D divided by N s^2. The paper's D itself (object frame, m^2) is reported too.
///
/// ### Robust loss
/// Huber on r: rho(r) = r^2 for |r| <= delta, 2 delta |r| - delta^2 beyond, solved by iteratively
/// reweighted Levenberg-Marquardt (weights min(1, delta / |r|)). delta = MatchConfig::huber_delta, in
/// scan metres (default 5 mm: a few times the sensor noise, well below the object sizes).
///
/// ### Parameters and Jacobians
/// 7 parameters, updated multiplicatively: log-scale (s <- s e^sigma), a rotation increment on so(3)
/// (R <- exp([w]x) R) and a translation (t <- t + delta). The scan is centred on its centroid c first
/// (q_i = p_i - c, so rotations turn about the scan's middle), x_i = s R q_i + t, and with g = grad psi(x_i)
/// (from LevelSetField::ValueAndGradient):
///   dr/dsigma = g . (R q_i) - r,   dr/dw = (R q_i) x g,   dr/dt = g / s.
/// The log-scale is projected onto [log scale_min, log scale_max] after every step.
///
/// ### Starts and coarse to fine
/// Starts: the scan's principal axes aligned to the object's (of the zero level set, taken from the grid
/// nodes within a voxel of it) with all 4 proper sign combinations, plus `num_uniform_starts` rotations
/// spread uniformly over SO(3) (deterministic super-Fibonacci spiral, Alexa 2022). Each start takes its
/// translation from the centroids and its scale from the ratio of RMS radii (clamped to the range). Every
/// start runs on a voxel-downsampled scan (coarse_voxel); the best `num_refine` distinct results continue on
/// a finer downsample (fine_voxel) and the best one finishes on the full scan.
///
/// ### Scale prior: why the range is [0.8, 1.25] (decision, measured with bench_match)
/// D is one-sided: it measures how far the scan lies from the model, never how much of the model the scan
/// leaves unexplained. A partial scan therefore fits a *larger* item that contains a similar piece at
/// least as well as its own item: with the old range [0.5, 2] every misidentification on bench_match's
/// scan sets went to a larger item at s*a = 0.49-0.59 (a = the scan's true size factor): a soup bowl scan
/// at half size inside a cereal bowl, a cereal bowl in the wine glass's cup, a salad plate in a saucer's
/// well, a coupe plate in a salad plate. In each case the true item's own fit had converged (its residual
/// was below that of its true pose): the runner-up genuinely fitted better, by margins of 0.5-12%. With 3
/// views both faces of the thin walls are seen and the scan's whole wall can sink into the larger item's
/// single wall (56-71% of the points inside its material, against 33-57% for the true fit), which is why 3
/// views without normals were worse than 1 view (88 against 92% top-1 over 50 scans). The default range
/// now encodes what a kitchen database means: an item in the world is 0.8 to 1.25 times the size of its
/// database model (s is the inverse of that size factor). Inside that prior the remaining confusion is
/// dinner plate against salad plate: the salad plate scaled by 1.31 is the dinner plate to within 1-2 mm
/// (diameter, well, rim height, foot ring), so a dinner plate at 0.8-0.95 of its size is the salad plate
/// at 1.05-1.25 up to a 0.7 mm difference in wall thickness and about 1.5 mm of rim height, at the level
/// of 1-3 mm noise. Coverage terms (the fraction of the model's visible surface explained) would address
/// the one-sidedness itself; they need the views' directions and occlusion and are not implemented.
/// Through-wall correction (MatchConfig::through_wall_correction, on by default): with normals, a point
/// that noise pushed right through a thin wall (outside its far face, its sensor-side normal opposing the
/// gradient) gets as residual the distance back to its own face through the wall, found by marching along
/// the normal. Without it such a point pays only its distance to the far face, which favours the thinner
/// of two near neighbours: at SwissRanger noise (3.4-4.2 mm on 2.6-3.2 mm walls) a salad plate scaled up
/// was taken for the dinner plate and the other way round. Measured with bench_match_sensors (SwissRanger,
/// 400 scenes, with free space): 3 views 96.5 -> 97.75 % top-1, 1 view 94.25 -> 95.0 %, scale error
/// median 0.9 -> 0.6-0.9 %. On bench_match's synthetic scans (3 views from anywhere, both faces seen,
/// 1-3 mm noise) it costs one scan in 50 (98 against 100 %, 3 views with normals); see BENCHMARKS.md.
///
/// ### Free space (an extension of the paper's D; used only when the range images are given)
/// D cannot see what the scan should have shown. With the views the scan was taken from, a fit is also
/// charged for the part of the object's surface that lies in space the sensor saw through (free_space.h):
/// a mug fitted to a tumbler's scan with its handle where the sensor saw the table, a plate fitted upside
/// down to an upside-down plate so that its rim floats above the seen table. Among the refined starts of
/// an object the one with the smallest robust cost (1 + w f) goes on to the full scan, and objects are
/// ranked by score = mean_sq_residual (1 + w f). Measured with bench_match_sensors (SwissRanger, 400
/// scenes): see BENCHMARKS.md.
///
/// ### Known bias (measured with bench_match, 3 views)
/// Without normals the estimated scale comes out low: by 0.2-0.4% on noise-free scans, ~0.8% (median)
/// with 1 mm noise, ~2% with 1-3 mm and ~3.5% with 3 mm. The main cause is the thin walls of the kitchen
/// items (2.5 mm): a noisy point pushed past the mid-plane of a wall is matched to the other face, at a
/// smaller |psi|, which rewards shrinking the scan into the walls (a solid sphere or box shows only
/// 0.4-0.8% at 3 mm, the sphere's matching the sigma^2 / radius outward shift of tangential noise on a
/// curved surface). The same effect makes a dinner plate match a salad plate scaled up now and then.
/// Sensor-oriented normals (the PointCloud overloads) correct crossed points and cut the bias to ~1.7%
/// median at 1-3 mm noise; per-view smoothing by local plane projection was tried and measured no gain.
///
/// Everything is deterministic: same input, same result, whatever the number of threads.

#include <string>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "dishload/geometry/level_set.h"
#include "dishload/geometry/point_cloud.h"
#include "dishload/perception/free_space.h"

namespace dishload {

/// Options for MatchToObject / MatchToDatabase. Lengths are metres of the scan.
struct MatchConfig {
  double scale_min = 0.8;  ///< lower bound of s, > 0
  double scale_max = 1.25;  ///< upper bound of s, >= scale_min
  double huber_delta = 0.005;  ///< Huber threshold on r (scan metres), > 0
  int num_uniform_starts = 32;  ///< uniform SO(3) starts besides the 4 principal-axes starts (>= 0)
  double coarse_voxel = 0.012;  ///< voxel of the coarse downsample (> 0); every start runs on it
  double fine_voxel = 0.004;    ///< voxel of the intermediate downsample (> 0)
  int num_refine = 3;           ///< coarse results refined further (>= 1)
  int coarse_iterations = 15;   ///< LM iterations per start on the coarse scan (>= 1)
  int fine_iterations = 20;     ///< on the fine downsample (>= 1)
  int full_iterations = 15;     ///< on the full scan (>= 0; 0 skips the full-scan stage)
  /// Converged when the relative decrease of the robust cost is below this and the step is tiny.
  double tolerance = 1e-7;
  /// With views (the overloads that take FreeSpaceView): the weight w of the seen-through fraction f in
  /// the score, score = mean_sq_residual (1 + w f), by which refined starts are chosen and objects ranked
  /// (>= 0; 0 ignores free space). See "Free space" above.
  double free_space_weight = 3.0;
  /// With normals: also correct points that noise pushed right through a thin wall (outside its far face,
  /// normal opposing the gradient): their residual is the distance back to their own face through the
  /// wall. See "Known bias" above.
  bool through_wall_correction = true;
  FreeSpaceConfig free_space;  ///< the free-space check (free_space.h)
};

/// One object's best fit to a scan.
struct MatchResult {
  double scale{1.0};                                           ///< s
  Eigen::Matrix3d R_MS{Eigen::Matrix3d::Identity()};           ///< rotation of S into M
  Eigen::Vector3d p_MS{Eigen::Vector3d::Zero()};               ///< translation t (origin of S in M)
  /// (1/N) sum r_i^2 over the full scan, r_i = psi / s (scan units, m^2): the ranking score.
  double mean_sq_residual{0.0};
  double robust_cost{0.0};  ///< (1/N) sum Huber(r_i) at the result (scan units, m^2)
  double D{0.0};            ///< the paper's D = sum psi(s R p_i + t)^2 (object frame, m^2)
  int iterations{0};        ///< LM iterations of the winning start, over all stages
  bool converged{false};    ///< whether the final stage met the tolerance before its iteration limit
  /// With views: the fraction of the object's surface samples, posed by this fit, that the views saw
  /// through (free_space.h); 0 without views.
  double seen_through{0.0};
  /// The ranking score: mean_sq_residual (1 + free_space_weight seen_through); mean_sq_residual without views.
  double score{0.0};
  /// Maps a scan point into M: s R_MS p_S + p_MS.
  Eigen::Vector3d ToObject(const Eigen::Vector3d& p_S) const { return scale * (R_MS * p_S) + p_MS; }
};

/// Shape summary of a level-set field used to seed the matcher: centroid, principal axes and RMS radius
/// of its zero level set (grid nodes with |psi| <= 0.87 h, weighted by 1 - |psi| / h).
struct LevelSetShape {
  Eigen::Vector3d centroid_M{Eigen::Vector3d::Zero()};
  Eigen::Matrix3d axes_M{Eigen::Matrix3d::Identity()};  ///< columns: principal axes, decreasing variance, det +1
  Eigen::Vector3d variances{Eigen::Vector3d::Zero()};   ///< along the axes, m^2
  double rms_radius{0.0};                               ///< about the centroid, m
};

/// Computes the shape summary. Throws InvalidInput if no node is near the zero level set.
LevelSetShape CalcLevelSetShape(const LevelSetField& psi);

/// Best scaled rigid fit of the scan to one object.
/// @param p_S    #P scan points in S (#P >= 3, all finite).
/// @param psi    the object's level-set field in M.
/// @param shape  CalcLevelSetShape(psi), if already known (else computed).
/// Throws InvalidInput on an empty or too small scan, a non-finite point, a bad config, or a field
/// without a zero level set.
MatchResult MatchToObject(const std::vector<Eigen::Vector3d>& p_S, const LevelSetField& psi,
                          const MatchConfig& config = {});
MatchResult MatchToObject(const std::vector<Eigen::Vector3d>& p_S, const LevelSetField& psi,
                          const LevelSetShape& shape, const MatchConfig& config = {});
/// The same with optional per-point normals: scan_S.normals empty, or one unit normal per point oriented
/// toward the sensor that saw it (EstimateNormals with kTowardViewpoint on each view before merging).
/// With normals, the fine and full stages correct points that crossed a thin wall (see the known bias
/// above): a point inside the object whose normal, rotated into M, opposes the level-set gradient
/// (cosine < -0.3) gets as residual the distance to its own face, found by marching along the normal to
/// the zero crossing (at most 10 mm), with the normal as gradient.
MatchResult MatchToObject(const PointCloud& scan_S, const LevelSetField& psi, const LevelSetShape& shape,
                          const MatchConfig& config = {});

/// The pose residuals at a given pose (no optimisation), on the full scan: fills mean_sq_residual,
/// robust_cost and D of a copy of `pose`.
MatchResult EvaluateMatch(const std::vector<Eigen::Vector3d>& p_S, const LevelSetField& psi,
                          const MatchResult& pose, const MatchConfig& config = {});

// -----------------------------------------------------------------------------------------------------
/// @name Database
/// @{

/// One database object: a name, its level-set field and shape summary.
struct MatchObject {
  std::string name;
  LevelSetField psi;
  LevelSetShape shape;
  /// Points on its surface in M, for free-space checks (CalcLevelSetSurfaceSamples, 4 mm apart); the
  /// overloads with views need them.
  std::vector<Eigen::Vector3d> surface_M;
};

/// Makes a database entry (computes the shape summary and the surface samples).
MatchObject MakeMatchObject(std::string name, LevelSetField psi);

/// Builds the database from a manifest (assets/scene.h): for each object, its mesh is loaded and its
/// level set loaded from (or built into) `cache_dir`/<name>.levelset with LoadOrBuildLevelSet. The
/// directory is created if missing. Throws FileError for a bad manifest, mesh or cache directory.
/// @param config  grid layout, e.g. voxel_size = 0.002, padding = 0.02.
std::vector<MatchObject> BuildMatchDatabase(const std::string& manifest_path, const std::string& cache_dir,
                                            const LevelSetConfig& config);

/// One ranked database entry.
struct DatabaseMatch {
  int object{-1};  ///< index into the database
  std::string name;
  MatchResult result;
};

/// The ranking of every database object for a scan.
struct DatabaseMatchResult {
  /// All objects, ascending by result.score (= mean_sq_residual without views; ties by database index).
  std::vector<DatabaseMatch> ranking;
  int winner{-1};  ///< database index of C(Omega) = ranking[0].object
  /// Relative score gap to the runner-up: (second - best) / second, in [0, 1]; 1 for a database of one.
  double margin{1.0};
};

/// Matches the scan against every object (OpenMP over objects; each object's fit is independent of the
/// thread that runs it, so the result does not depend on the thread count). Throws InvalidInput for an
/// empty database and everything MatchToObject throws.
DatabaseMatchResult MatchToDatabase(const std::vector<Eigen::Vector3d>& p_S,
                                    const std::vector<MatchObject>& database, const MatchConfig& config = {});
/// The same with optional normals (see MatchToObject).
DatabaseMatchResult MatchToDatabase(const PointCloud& scan_S, const std::vector<MatchObject>& database,
                                    const MatchConfig& config = {});
/// The same with the range images the scan came from (S = W of the views): free space ranks the refined
/// starts of each object and the objects (see "Free space" above). Throws InvalidInput besides for an
/// object without surface samples and for the views' errors (CalcSeenThroughFraction).
DatabaseMatchResult MatchToDatabase(const PointCloud& scan_S, const std::vector<MatchObject>& database,
                                    const std::vector<FreeSpaceView>& views, const MatchConfig& config = {});
/// One object with views (as MatchToDatabase with views does for each object).
MatchResult MatchToObject(const PointCloud& scan_S, const MatchObject& object, const std::vector<FreeSpaceView>& views,
                          const MatchConfig& config = {});
/// @}

}  // namespace dishload
