// Level sets of meshes: sampling MeshTree::SignedDistance, and the file cache keyed by the mesh
// fingerprint and the config. Kept apart from level_set.cpp so that the callback build links without the
// tree.
#include <filesystem>
#include <optional>
#include <string>
#include <system_error>

#include "dishload/core/error.h"
#include "dishload/core/log.h"
#include "dishload/geometry/level_set.h"
#include "dishload/geometry/mesh_tree.h"

namespace dishload {

namespace {

Eigen::AlignedBox3d MeshBounds(const TriangleMesh& mesh) {
  Eigen::Vector3d lo, hi;
  mesh.CalcBounds(&lo, &hi);
  return Eigen::AlignedBox3d(lo, hi);
}

// The cached field if `cache_path` holds a valid file for this fingerprint and config, else nothing.
std::optional<LevelSetField> TryLoadCache(const std::string& cache_path, std::uint64_t fingerprint,
                                          const LevelSetConfig& config) {
  std::error_code ec;
  if (!std::filesystem::exists(cache_path, ec)) return std::nullopt;
  try {
    LevelSetField field = LevelSetField::Load(cache_path);
    if (field.source_fingerprint() == fingerprint && SameLevelSetConfig(field.config(), config)) return field;
  } catch (const FileError& e) {
    Warn(std::string("LoadOrBuildLevelSet: ignoring the unreadable cache, rebuilding: ") + e.what());
  }
  return std::nullopt;
}

void SaveCache(const LevelSetField& field, const std::string& cache_path) {
  const std::filesystem::path parent = std::filesystem::path(cache_path).parent_path();
  if (!parent.empty()) {
    std::error_code ec;
    std::filesystem::create_directories(parent, ec);
    if (ec) throw FileError(cache_path, "cannot create the cache directory " + parent.string() + ": " + ec.message());
  }
  field.Save(cache_path);
}

}  // namespace

LevelSetField BuildLevelSet(const MeshTree& tree, const LevelSetConfig& config) {
  const TriangleMesh& mesh = tree.mesh();
  return BuildLevelSet([&tree](const Eigen::Vector3d& p_MQ) { return tree.SignedDistance(p_MQ).signed_distance; },
                       MeshBounds(mesh), config, CalcMeshFingerprint(mesh));
}

LevelSetField LoadOrBuildLevelSet(const MeshTree& tree, const LevelSetConfig& config, const std::string& cache_path,
                                  bool* loaded_from_cache) {
  if (std::optional<LevelSetField> cached = TryLoadCache(cache_path, CalcMeshFingerprint(tree.mesh()), config)) {
    if (loaded_from_cache != nullptr) *loaded_from_cache = true;
    return std::move(*cached);
  }
  LevelSetField field = BuildLevelSet(tree, config);
  SaveCache(field, cache_path);
  if (loaded_from_cache != nullptr) *loaded_from_cache = false;
  return field;
}

LevelSetField LoadOrBuildLevelSet(const TriangleMesh& mesh, const LevelSetConfig& config,
                                  const std::string& cache_path, bool* loaded_from_cache) {
  if (std::optional<LevelSetField> cached = TryLoadCache(cache_path, CalcMeshFingerprint(mesh), config)) {
    if (loaded_from_cache != nullptr) *loaded_from_cache = true;
    return std::move(*cached);
  }
  LevelSetField field = BuildLevelSet(MeshTree::Build(mesh), config);
  SaveCache(field, cache_path);
  if (loaded_from_cache != nullptr) *loaded_from_cache = false;
  return field;
}

}  // namespace dishload
