#pragma once
/// @file
/// Writing the whole asset database (the generator behind apps/make_assets and the committed assets/).

#include <string>

namespace dishload {

/// Writes into `dir` (created if needed):
///   objects/<name>.obj, objects/manifest.csv          the kitchen items (kitchen.h) and their manifest
///   dishwashers/<dw>/<rack>_rack.ply                  rack mesh, binary PLY (dishwasher.h)
///   dishwashers/<dw>/<rack>_wires.csv                 wire list, one capped cylinder per line
///   dishwashers/<dw>/<rack>_cloud.pcd                 dense cloud with normals, binary PCD (120k points for
///                                                     a lower rack, 80k for an upper one)
///   scenes/default.scene                              dishwasher dw1, lower rack, the dinner plate
///   README.md                                         what is where, with the figures
/// Deterministic: the same bytes on every run and at any thread count (fixed seeds, serial output order).
/// Every item is checked watertight (CheckMesh) before it is written; masses come from
/// CalcMassProperties, minus the estimated handle/wall overlap of mugs. Returns a short summary, one line
/// per item and per rack. Throws FileError (writing) or InvalidInput (a mesh that is not watertight).
std::string GenerateAssets(const std::string& dir);

}  // namespace dishload
