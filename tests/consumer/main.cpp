// Builds against an installed dishload and checks one real computation end to end.
#include <cmath>
#include <iostream>

#include <dishload/geometry/mass_properties.h>
#include <dishload/geometry/mesh_tree.h>
#include <dishload/geometry/primitives.h>

int main() {
  const dishload::TriangleMesh box = dishload::MakeBox(Eigen::Vector3d(0.1, 0.2, 0.3));
  const dishload::MeshTree tree = dishload::MeshTree::Build(box);
  const double d = tree.SignedDistance(Eigen::Vector3d(0.0, 0.0, 0.0)).signed_distance;
  const dishload::MassProperties mp = dishload::CalcMassProperties(box, 1000.0);
  const bool ok = std::abs(d + 0.05) < 1e-12 && std::abs(mp.volume - 0.006) < 1e-12;
  std::cout << "consumer: signed distance at centre " << d << " m, volume " << mp.volume << " m^3 -> "
            << (ok ? "ok" : "WRONG") << "\n";
  return ok ? 0 : 1;
}
