#pragma once
/// @file
/// The kitchen items the robot loads: plates, bowls, mugs, glasses, built deterministically as closed
/// triangle meshes with real-world dimensions, plus the material figures and the base placing orientation
/// the asset manifest records.
///
/// Object frame O (every item): metres, origin at the centre of the base (the lowest plane the item stands
/// on upright, z = 0 at its lowest point), z up along the axis of revolution, x towards the handle of a mug.
///
/// Every body is one surface of revolution of a closed profile in the (r, z) half plane, traversed
/// counter-clockwise (MakeRevolved): thin walls are genuine solids, the outer and inner surfaces joined at
/// the rim by a rounded lip. A mug is two closed components: the body, and a handle swept along a C-shaped
/// centre line whose two ends are embedded in the wall. The handle overlaps the wall there (the mesh is the
/// union as two overlapping closed shells, not a boolean union), so a divergence-theorem volume counts the
/// two embedded stubs twice (a few tenths of a cm^3, see KitchenItem::overlap_volume).

#include <string>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "dishload/geometry/triangle_mesh.h"

namespace dishload {

/// The classes the manifest uses; each has one base placing orientation (CalcPlacingRotation).
enum class ItemClass { kPlate, kSaucer, kBowl, kMug, kGlass, kTumbler };

/// "plate", "saucer", "bowl", "mug", "glass", "tumbler".
const char* ToString(ItemClass c);
/// Inverse of ToString; throws InvalidInput for an unknown name (listing the known ones).
ItemClass ParseItemClass(const std::string& name);

/// Base placing orientation R_PO of a class: the rotation taking vectors in the object frame O to the
/// placement frame P. P is the frame of a rack slot: z up (world up), x along the row of tines the item
/// goes into (the direction in which the tines are spaced).
///  - plate, saucer: stands on its rim between tines, face across the row: R_PO = Ry(+90 deg), so the object
///    axis z_O points along x_P (the row) and the plate's plane is the y_P z_P plane.
///  - bowl, mug, glass, tumbler: mouth down: R_PO = Rx(180 deg), z_O = -z_P (the mug handle x_O stays x_P).
/// The item's lowest point then lies below P's origin (by the rim radius for a plate, by the height for
/// the others); a placer lifts it onto the rack floor.
Eigen::Quaterniond CalcPlacingRotation(ItemClass c);

/// A material's figures as the manifest records them.
struct Material {
  std::string name;      ///< "porcelain" or "glass"
  double density{0.0};   ///< kg/m^3
  /// Coulomb friction coefficient against the PVC/nylon-coated rack wire, dry. An engineering estimate, not
  /// a measurement: glazed porcelain or glass on a polymer coating is usually put at 0.3 - 0.5; we take 0.4
  /// (porcelain) and 0.35 (glass). Wet contact in a running dishwasher would be lower.
  double friction{0.0};
};
/// Porcelain: 2400 kg/m^3, friction 0.4.
Material Porcelain();
/// Soda-lime glass: 2500 kg/m^3, friction 0.35.
Material Glass();

/// One generated item.
struct KitchenItem {
  std::string name;                  ///< manifest key, for example "dinner_plate_27"
  ItemClass item_class{ItemClass::kPlate};
  Material material;
  std::string description;           ///< one line: what it models, main dimensions
  /// Design targets (m): outer diameter of the body (without a handle) and overall height.
  double nominal_diameter{0.0};
  double nominal_height{0.0};
  /// The body's closed (r, z) profile, counter-clockwise, first and last points on the axis (poles), in O.
  std::vector<Eigen::Vector2d> profile;
  /// Closed components in O: [0] the revolved body, [1] the handle (mugs only).
  std::vector<TriangleMesh> components;
  /// Handle centre line in O (mugs only; empty otherwise), its two end points embedded in the wall.
  std::vector<Eigen::Vector3d> handle_path;
  double handle_radius{0.0};
  /// Estimated volume (m^3) that the handle shares with the wall (counted twice in `mesh`'s volume).
  double overlap_volume{0.0};
  /// All components concatenated (no welding): what is written to the mesh file.
  TriangleMesh mesh;
};

/// The names MakeKitchenItem accepts, in manifest order.
std::vector<std::string> KitchenItemNames();

/// Builds one item by name (deterministic: same vertices bit for bit on every run). Throws InvalidInput for
/// an unknown name.
KitchenItem MakeKitchenItem(const std::string& name);

/// Every item of KitchenItemNames(), in that order.
std::vector<KitchenItem> MakeKitchenItems();

}  // namespace dishload
