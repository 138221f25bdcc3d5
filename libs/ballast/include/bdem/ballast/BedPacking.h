#pragma once
// Packing a ballast bed: place clusters without overlaps above the floor, rain them under gravity,
// compact with a temporary plate, trim to the code cross-section, and relax to equilibrium.
//
// While they fall and are compacted the particles are rigid clumps (the bed's breakage history starts
// at the end of packing, and a clump has one body where a cluster has one per sphere, which allows a
// longer step); afterwards each becomes a cluster of spheres joined by contact bonds at its tangent
// pairs. The settling after trimming runs on the clumps with the mass still scaled but gravity divided
// by the same factor, so the static forces are the real ones; the clusters at the real density and
// gravity then carry the same forces, and a last relaxation checks the ratio criterion.

#include "bdem/ballast/Cluster.h"
#include "bdem/ballast/Materials.h"
#include "bdem/ballast/StageCheckpoints.h"
#include "bdem/core/State.h"
#include "bdem/geometry/BedSection.h"

#include <functional>
#include <string>
#include <limits>
#include <vector>

namespace bdem {
class Random;
}

namespace bdem::ballast {

enum class CompactionControl { Force, Displacement, None };

/// NaN: a gravity the caller did not give (packBed passes run.gravity).
inline constexpr double kUnsetGravity = std::numeric_limits<double>::quiet_NaN();

struct PackingSettings {
    double gravity = kUnsetGravity; ///< magnitude, along -z; no default here: controlDict's run.gravity [m/s^2]
    double timeStepSafety = 0.5;
    core::StepLimit stepLimit = core::StepLimit::Bound; ///< what timeStepSafety is a fraction of
    double densityScale = 100.0; ///< mass scaling while raining and compacting (quasi-static) [-]
    double placementLevelStep = 0.25; ///< level rise per failed batch, in bounding radii [-]
    int placementTries = 40;

    double rainDamping = 0.7;
    double rainRatio = 0.05;       ///< rain ends when the unbalanced ratio falls below this [-]
    double rainMaxTime = 3.0;      ///< [s]

    CompactionControl compaction = CompactionControl::Force;
    double compactionPressure = 50e3; ///< force control: plate pressure [Pa] (at real density)
    double compactionLevel = 0.35;    ///< displacement control: final plate level [m]
    double compactionSpeed = 0.1;     ///< plate speed limit [m/s]
    double compactionRatio = 0.02;
    double compactionMaxTime = 2.0;   ///< [s]

    bool slopeWalls = true; ///< hold the trimmed slopes with walls (free slopes creep: 1:1.75 is steeper than atan(0.5))
    double relaxDamping = 0.7;
    double relaxRatio = 0.01;
    double relaxMaxTime = 2.0; ///< [s]
    /// The bed is also at rest when its mass centre sinks slower than this over each of two consecutive
    /// windows of relaxCreepWindow with the ratio below relaxCreepRatio at the end of each, in the
    /// settling, unloading and bonded relaxation; 0: the ratio only [m/s]
    double relaxCreepSpeed = 0.0;
    double relaxCreepWindow = 0.05; ///< [s]
    double relaxCreepRatio = 0.05;

    int checkInterval = 200; ///< steps between convergence checks
    /// checks between checkpoints within a phase (there is one at the end of each phase too); 0: only those
    int checkpointEvery = 100;
    double kineticDecay = 0.01; ///< a phase also needs its kinetic energy below this fraction of its peak
    int threads = 1;
    double progressInterval = 5.0; ///< [s] wall time
};

/// How one phase went.
struct PhaseReport {
    std::string name;
    std::int64_t steps = 0;
    double simulatedTime = 0; ///< [s]
    double wallTime = 0;      ///< [s]
    double finalRatio = 0;
    bool converged = false;
    /// The sinking speed of the moving bodies' mass centre over the last creep window (NaN: no window
    /// was measured) [m/s], and whether the phase ended at rest by that creep criterion, not the ratio.
    double creepSpeed = std::numeric_limits<double>::quiet_NaN();
    bool atRestByCreep = false;
};

struct PackingResult {
    core::State state;
    std::vector<int> clusterTemplate; ///< per kept cluster: index into the template list
    std::vector<PhaseReport> phases;
    std::size_t placed = 0, trimmed = 0;
    std::size_t bondsBrokenWhileRelaxing = 0;
};

/// Pack the bed. `templates` are the particles in the order they are placed. Throws NumericalError
/// when the relaxation does not reach its ratio in relaxMaxTime. With checkpoints.sink, a checkpoint at
/// the end of every phase and every checkpointEvery checks within one; with a checkpoint to resume
/// from, the packing goes on from it and ends bit-identical to one that never stopped (`rng` is then
/// left as the placement left it).
PackingResult packBed(const std::vector<ClusterTemplate>& templates, const geometry::BedSection& section,
                      const MaterialSet& materials, const PackingSettings& settings, Random& rng,
                      const StageCheckpoints& checkpoints = {});

} // namespace bdem::ballast
