#pragma once
// The engine's record types: bonds and their failures, walls, and the settings of a run. They are rows
// of the state tables (State.h) and the vocabulary of the Simulation's interface.

#include "bdem/core/Material.h"
#include "bdem/core/Types.h"

#include <array>
#include <cmath>
#include <cstdint>
#include <limits>
#include <string>
#include <vector>

namespace bdem::core {

enum class BondState : std::uint8_t { Intact = 0, BrokenTension = 1, BrokenShear = 2 };

/// A contact bond between two spheres (normally members of one cluster).
struct Bond {
    std::int32_t i = -1, j = -1; ///< sphere indices, i < j
    BondStrength strength;
    BondState state = BondState::Intact;
};

/// What the engine records when a bond fails.
struct BondBreak {
    double time = 0;          ///< simulated time [s]
    std::int64_t step = 0;    ///< step index
    std::int32_t bond = -1;   ///< index into bonds()
    std::int32_t sphereI = -1, sphereJ = -1;
    std::int32_t group = -1;  ///< group (cluster) id of sphere i
    BondState mode = BondState::BrokenTension;
    Vec3 position = Vec3::Zero(); ///< contact point [m]
    double normalForce = 0;  ///< normal force at failure, tension negative [N]
    double shearForce = 0;   ///< shear force magnitude at failure [N]
};

enum class WallKind : std::uint8_t { Plane, Mesh };

/// A wall: an infinite one-sided plane or a set of triangle facets, moving rigidly by translation.
struct Wall {
    WallKind kind = WallKind::Plane;
    std::string name;
    Vec3 point = Vec3::Zero();  ///< plane: a point on it
    Vec3 normal = Vec3::UnitZ(); ///< plane: unit normal pointing to the side where spheres are
    std::vector<std::array<Vec3, 3>> facets; ///< mesh: triangles
    WallMaterial material;
    Vec3 velocity = Vec3::Zero(); ///< prescribed translation velocity [m/s]
    /// Force control: when servo is on, velocity along servoAxis is set each step to
    /// gain * (targetForce - measured), clipped to maxSpeed; measured = force on spheres . servoAxis.
    bool servo = false;
    Vec3 servoAxis = Vec3::UnitZ();
    double servoTargetForce = 0; ///< [N]
    double servoGain = 0;        ///< [m/(N s)]
    double servoMaxSpeed = 0;    ///< [m/s]
    Vec3 force = Vec3::Zero();   ///< total force the wall exerted on spheres in the last step [N]
    Vec3 displacementSinceBuild = Vec3::Zero();
    Vec3 lastMove = Vec3::Zero(); ///< translation in the last step
};

/// What the automatic time step (and the check of a fixed one) takes as the stability limit.
enum class StepLimit : std::uint8_t {
    /// A bound on the largest eigenfrequency summed over every neighbour candidate, touching or not:
    /// rigorous until the next rebuild, and 1.5 to 2 times below the real limit in a dense bed.
    Bound = 0,
    /// The largest eigenfrequency of the contacts that touch and the intact bonds, by power iteration
    /// at every rebuild, with margins for a contact that closes before the next rebuild and for the
    /// iteration's approach from below; never below the bound. See doc/engine.md, "Time step".
    Spectral = 1
};

/// Settings of a run; all validated by Simulation::setSettings.
struct Settings {
    Vec3 gravity = Vec3(0, 0, -9.81);   ///< [m/s^2]
    double localDamping = 0.0;          ///< PFC local damping alpha, [0, 1)
    double neighbourSkin = 0.0;         ///< Verlet skin [m]; 0 picks 0.2 * mean radius
    StiffnessConvention stiffnessConvention = StiffnessConvention::PerBallSeries;
    bool trackEnergy = true;            ///< keep the energy ledger (friction, damping, dashpot losses)
    int threads = 1;
    /// Guards: a contact overlap above this fraction of the smaller radius stops the run.
    double maxOverlapRatio = 0.5;
    /// Guard: the run stops when |energy residual| exceeds this fraction of the energy scale.
    double maxEnergyResidualRatio = 0.5;
    /// Guard: bodies outside this box stop the run (default: unbounded).
    Vec3 domainMin = Vec3::Constant(-std::numeric_limits<double>::infinity());
    Vec3 domainMax = Vec3::Constant(std::numeric_limits<double>::infinity());
    /// Steps between the guard checks that need a full pass (energy balance).
    int guardInterval = 1000;
    /// A periodic axis (0 x, 1 y, 2 z; -1 none): the scene repeats every periodicLength along it, from
    /// periodicOrigin. Pairs across the boundary interact with the minimum image; positions stay
    /// unwrapped (continuous), and a body's image is floor((x - origin) / length) (see doc/engine.md).
    int periodicAxis = -1;
    double periodicOrigin = 0.0; ///< [m]
    double periodicLength = 0.0; ///< [m], > 2 (2 r_max + skin) when periodicAxis >= 0
    bool periodic() const { return periodicAxis >= 0; }
    /// Which period x lies in: floor((x - origin) / length) along the axis; 0 without a periodic axis.
    std::int64_t imageOf(const Vec3& x) const {
        return periodic() ? static_cast<std::int64_t>(std::floor((x[periodicAxis] - periodicOrigin) / periodicLength)) : 0;
    }
    /// x moved by whole periods into [origin, origin + length) along the axis; x itself without one.
    Vec3 wrapped(Vec3 x) const {
        if (periodic()) x[periodicAxis] -= periodicLength * static_cast<double>(imageOf(x));
        return x;
    }
    /// A separation d moved by whole periods to its nearest image; d itself without a periodic axis.
    Vec3 nearestImage(Vec3 d) const {
        if (periodic()) d[periodicAxis] -= periodicLength * std::nearbyint(d[periodicAxis] / periodicLength);
        return d;
    }
    StepLimit stepLimit = StepLimit::Bound;
    /// Mirror planes (symmetry boundaries), one bit per plane: bit a (0 x, 1 y, 2 z) is a lower plane
    /// at x_a = mirrorLower[a], bit 3 + a an upper plane at x_a = mirrorUpper[a]. The model lies between
    /// them and stands for the scene mirrored across each: a sphere near a plane meets the images of the
    /// spheres there (see doc/engine.md, "Mirror planes"). Not along the periodic axis.
    int mirrorPlanes = 0;
    Vec3 mirrorLower = Vec3::Zero(), mirrorUpper = Vec3::Zero(); ///< [m]
    bool mirrored() const { return mirrorPlanes != 0; }
    /// The position of plane bit b (0..5).
    double mirrorPlane(int bit) const { return bit < 3 ? mirrorLower[bit] : mirrorUpper[bit - 3]; }
};

/// The image of the model through a set of mirror planes (a mask of Settings::mirrorPlanes bits, at
/// most one per axis): x -> R x + c with R diagonal (+-1). Velocities map by R, angular velocities and
/// torques (pseudo-vectors) by det(R) R.
struct MirrorImage {
    Vec3 sign = Vec3::Ones(), offset = Vec3::Zero();
    double det = 1;
    MirrorImage() = default;
    MirrorImage(const Settings& settings, unsigned mask) {
        for (int bit = 0; bit < 6; ++bit)
            if (mask & (1u << bit)) {
                const int axis = bit % 3;
                sign[axis] = -1;
                offset[axis] = 2.0 * settings.mirrorPlane(bit);
                det = -det;
            }
    }
    Vec3 point(const Vec3& x) const { return sign.cwiseProduct(x) + offset; }
    Vec3 vector(const Vec3& v) const { return sign.cwiseProduct(v); }
    Vec3 pseudoVector(const Vec3& w) const { return det * sign.cwiseProduct(w); }
};

/// The sets of mirror planes within `mask` (its sub-masks), in increasing order, the empty set first:
/// the images of a part that the planes of `mask` cut, the part itself first.
inline std::vector<unsigned> mirrorSubsets(unsigned mask) {
    std::vector<unsigned> out;
    for (unsigned m = 0; m < 64; ++m)
        if ((m & ~mask) == 0) out.push_back(m);
    return out;
}

} // namespace bdem::core
