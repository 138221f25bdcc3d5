#pragma once
// Basic geometric types of the engine. Eigen's fixed-size types are part of core's public API.

#include <Eigen/Core>
#include <Eigen/Geometry>

namespace bdem::core {

using Vec3 = Eigen::Vector3d;
using Mat3 = Eigen::Matrix3d;
using Quat = Eigen::Quaterniond;

/// Which degrees of freedom of a body are held at their prescribed velocity (kinematic) instead of
/// being integrated from forces. Bit 0..2: translation x, y, z; bit 3: rotation (all three axes).
/// Bits 4..6 (clumps only): no rotation about the world axis x, y or z, the reaction being whatever
/// torque it takes, while the body turns freely about the others. Hold two of them (the body turns about
/// the third, a planar rotation) or none: a single held axis is not a constraint that finite rotations
/// keep. FixRotation overrides them.
enum DofMask : unsigned {
    FreeDofs = 0u,
    FixX = 1u,
    FixY = 2u,
    FixZ = 4u,
    FixTranslation = 7u,
    FixRotation = 8u,
    FixAll = 15u,
    HoldRotationX = 16u,
    HoldRotationY = 32u,
    HoldRotationZ = 64u,
    HoldRotationAxes = 112u,
    AllDofBits = 127u
};

/// The world axes (bits 0..2) about which a clump with these dofs may not rotate.
inline unsigned heldRotationAxes(unsigned dofs) { return (dofs & HoldRotationAxes) >> 4; }

} // namespace bdem::core
