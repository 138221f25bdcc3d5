#pragma once
// Steps shared by the tools that build and change a bed (packBed, placeSleeper, voidSleeper): random
// orientations, mass properties of a cluster, overlap tests while placing, phases that run to the
// ratio criterion, and the change from rigid particles to bonded clusters.

#include "bdem/ballast/BedPacking.h"
#include "bdem/core/Simulation.h"

#include <array>
#include <functional>
#include <unordered_map>

namespace bdem::ballast {

/// A uniformly distributed random rotation (normalised 4-d Gaussian).
core::Quat randomRotation(Random& rng);

/// Exact mass properties of non-overlapping equal spheres.
core::MassProperties clusterMassProperties(const std::vector<Vec3>& centres, double radius, double density);

/// Sphere centres hashed into cubic cells, for overlap tests while placing.
class SphereHash {
public:
    explicit SphereHash(double cell) : cell_(cell) {}
    bool overlaps(const Vec3& x, double r) const;
    void insert(const Vec3& x, double r);

private:
    std::array<long, 3> cellOf(const Vec3& x) const;
    static std::uint64_t key(long x, long y, long z);
    double cell_;
    std::unordered_map<std::uint64_t, std::vector<std::pair<Vec3, double>>> cells_;
};

/// How often a phase checks its end and reports.
struct PhaseControl {
    int checkInterval = 200;
    double kineticDecay = 0.01;
    double progressInterval = 5.0;
};

/// Step until the particle ratio is below ratioTarget (checked every checkInterval steps) or maxTime
/// passes. `ready` must also hold for the phase to end (the ratio alone can be small while particles
/// still fall or before a plate has arrived); with waitForKineticDecay the kinetic energy must also have
/// fallen to kineticDecay of its peak in the phase.
PhaseReport runPhase(core::Simulation& sim, const std::string& name, double ratioTarget, double maxTime,
                     const PhaseControl& control, const std::function<void()>& everyCheck = {},
                     const std::function<bool()>& ready = {}, bool waitForKineticDecay = true);

/// Highest sphere top.
double topOfBed(const core::Simulation& sim);

/// clumpTemplate values besides a template index.
constexpr int kKeepRigid = -1; ///< the clump stays rigid (the sleeper)
constexpr int kRelease = -2;   ///< the clump becomes spheres again; its bonds are in the table already

/// Turn the clumps with clumpTemplate[c] >= 0 into free member spheres joined by bonds at that
/// template's tangent pairs, at `density`; kRelease clumps become spheres at their material's density
/// with the bonds they had; kKeepRigid ones stay. The neighbour list and the energy ledger start afresh.
core::State clumpsToClusters(const core::State& in, const std::vector<ClusterTemplate>& templates,
                             const std::vector<int>& clumpTemplate, double density, const core::BondStrength& strength);

/// Bonded clusters as rigid clumps, for quasi-static stages where breakage is not measured: every group
/// of free spheres with consecutive indices and all its bonds intact becomes a clump (exact mass
/// properties of its spheres); its bonds stay in the table, dormant, and come back with
/// clumpsBackToClusters. A rigid particle has one body where a cluster has one per sphere and no bond
/// modes, so it allows a step several times longer.
struct RigidForm {
    core::State state;
    std::vector<int> clumpTemplate; ///< per clump of `state`: kKeepRigid or kRelease
    std::size_t rigid = 0;
};
RigidForm clustersToClumps(const core::State& clusters);
core::State clumpsBackToClusters(const core::State& rigid, const RigidForm& form);

/// Relax a bed to the ratio criterion, as rigid particles (then back to bonded clusters, which settle
/// until the ratio holds for them too) or as bonded clusters throughout.
struct RelaxOutcome {
    core::State state;
    std::vector<PhaseReport> phases;
    std::size_t bondsBroken = 0;
    bool converged = false;
    double finalRatio = 0, simulatedTime = 0;
};
/// stepFactor > 1 density-scales the main phase (Simulation::scaleInertiaForStep): the equilibrium is the
/// real one, the way there is not (the energy ledger is off meanwhile).
/// waitForKineticDecay: the main phase also needs its kinetic energy down to kineticDecay of its peak.
/// After a small disturbance the peak is small and that can take long; a caller that checks the result
/// again (voidSleeper's passes) may rely on the ratio alone.
RelaxOutcome relaxBed(const core::State& start, bool rigidParticles, double timeStepSafety, double ratio, double maxTime,
                      const PhaseControl& control, double stepFactor = 1.0, bool waitForKineticDecay = true);

} // namespace bdem::ballast
