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
enum DofMask : unsigned {
    FreeDofs = 0u,
    FixX = 1u,
    FixY = 2u,
    FixZ = 4u,
    FixTranslation = 7u,
    FixRotation = 8u,
    FixAll = 15u
};

} // namespace bdem::core
