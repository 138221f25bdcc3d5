#pragma once
// Mass, centroid and inertia of rigid bodies: from a known solid, or from a union of spheres.

#include "bdem/core/Types.h"

#include <vector>

namespace bdem::core {

/// Mass properties about the centroid, in the frame the inputs were given in.
struct MassProperties {
    double mass = 0;         ///< [kg]
    Vec3 centroid = Vec3::Zero(); ///< [m]
    Mat3 inertia = Mat3::Zero();  ///< inertia tensor about the centroid [kg m^2]
    double volume = 0;       ///< [m^3]
};

/// Principal moments (ascending) and the rotation whose columns are the principal axes (right-handed).
struct PrincipalAxes {
    Vec3 moments;
    Mat3 axes;
};

PrincipalAxes principalAxes(const Mat3& inertia);

/// Mass properties of the union of spheres (overlaps counted once) by voxel counting. voxelSize <= 0
/// picks 1/40 of the smallest radius. The error of a voxel estimate is O(voxelSize / radius).
MassProperties sphereUnionMassProperties(const std::vector<Vec3>& centres, const std::vector<double>& radii,
                                         double density, double voxelSize = 0);

/// Mass properties of a solid sphere.
MassProperties solidSphere(const Vec3& centre, double radius, double density);

/// Mass properties of a solid rectangular box centred at centre with edge lengths size.
MassProperties solidBox(const Vec3& centre, const Vec3& size, double density);

} // namespace bdem::core
