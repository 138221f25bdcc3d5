#pragma once
// Steps shared by the tools that build and change a bed (packBed, placeSleeper, voidSleeper): random
// orientations, mass properties of a cluster, overlap tests while placing, phases that run to the
// ratio criterion, and the change from rigid particles to bonded clusters.

#include "bdem/ballast/BedPacking.h"
#include "bdem/ballast/StageCheckpoints.h"
#include "bdem/core/Simulation.h"

#include <array>
#include <functional>
#include <map>
#include <optional>
#include <string>
#include <type_traits>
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

/// Where a phase stopped at a checkpoint stood, so that it goes on as if it had not stopped.
struct PhaseResume {
    double startTime = 0;        ///< simulated time at which the phase began [s]
    std::int64_t firstStep = 0;  ///< the step count then
    double peakKinetic = 0;      ///< the phase's largest kinetic energy so far [J]
    double wallTime = 0;         ///< wall time spent in it before [s]
    double creepWindowStart = 0; ///< simulated time at which the creep window in progress began [s]
    double creepWindowHeight = 0; ///< the moving bodies' mass centre height then [m]
    int calmWindows = 0;         ///< consecutive creep windows below the creep speed so far
};

/// How often a phase checks its end and reports, and its checkpoints.
struct PhaseControl {
    int checkInterval = 200;
    double kineticDecay = 0.01;
    double progressInterval = 5.0;
    /// Every checkpointEvery checks (counted from the phase's first step, so a resumed phase keeps the
    /// same rhythm) `checkpoint` gets the simulation and where the phase stands; it leaves the simulation
    /// as a run resumed from that checkpoint would find it. 0 or no function: none.
    int checkpointEvery = 0;
    std::function<void(core::Simulation&, const PhaseResume&)> checkpoint;
    const PhaseResume* resume = nullptr; ///< the phase continues from a checkpoint
    /// A second way to rest: the moving bodies' mass centre sinks slower than creepSpeed over each of
    /// creepWindows consecutive windows of creepWindow, with the ratio below creepRatio at the end of
    /// each (checked at the convergence checks; `ready` must hold too). For a bed whose slopes creep
    /// slowly while their slipping keeps the ratio above the target. The ratio cap is needed because a
    /// bed out of balance hardly moves while its contacts rebalance elastically. 0: the ratio only.
    double creepSpeed = 0.0;
    double creepWindow = 0.05;
    double creepRatio = 0.05;
    int creepWindows = 2;
    /// Simulated seconds per real second: a bed whose masses are all scaled by S under its real weight moves
    /// as the real bed does, sqrt(S) times slower. Its windows then last creepWindow * creepTimeScale of
    /// simulated time and its creep speeds are multiplied by creepTimeScale, so creepSpeed and creepWindow
    /// keep their meaning at the real density (1: the masses are the real ones).
    double creepTimeScale = 1.0;
    /// A body with an at-rest test of its own (the sleeper, BodyAtRest), left out of the creep's mass
    /// centre: weighed in, its motion would count against both tests, by the share of its mass in the
    /// model, which the bay's length and the symmetry planes change (-1: none).
    int creepExceptClump = -1;
    std::string creepExceptName; ///< for the log: "the mass centre without the sleeper"
};

/// What must hold besides the bed's criteria for a phase to end (the rain's particles down, the plate
/// arrived, the sleeper at rest). `describe`, where given, goes into every progress line: a phase that
/// has met the bed's criteria and waits on this one would otherwise show nothing that explains the wait.
struct PhaseCondition {
    std::function<bool()> holds;
    std::function<std::string()> describe;
    PhaseCondition() = default;
    template <class F, std::enable_if_t<std::is_invocable_r_v<bool, F&>, int> = 0>
    PhaseCondition(F condition) : holds(std::move(condition)) {}
    PhaseCondition(std::function<bool()> condition, std::function<std::string()> description)
        : holds(std::move(condition)), describe(std::move(description)) {}
    explicit operator bool() const { return static_cast<bool>(holds); }
};

/// For the log of a creep window: when the creep would fall below `limit` if it kept falling as it did
/// from the window before (`previous`, NaN: none) to this one, in windows of `window` seconds; empty
/// when this window is below the limit or there is no window before to compare with.
std::string creepOutlook(double previous, double current, double limit, double window);

/// Step until the particle ratio is below ratioTarget (checked every checkInterval steps), or the bed
/// creeps slower than control.creepSpeed where that is set, or maxTime passes. `ready` must also hold for the phase to end (the ratio alone can be small while particles
/// still fall or before a plate has arrived); with waitForKineticDecay the kinetic energy must also have
/// fallen to kineticDecay of its peak in the phase.
PhaseReport runPhase(core::Simulation& sim, const std::string& name, double ratioTarget, double maxTime,
                     const PhaseControl& control, const std::function<void()>& everyCheck = {},
                     const PhaseCondition& ready = {}, bool waitForKineticDecay = true);

/// A stage run as a chain of named phases (packBed's rain, compaction, ...), with a checkpoint at the end
/// of each phase and every checkpointEvery checks within one, and resumed from any of them bit for bit:
/// a phase that had ended is skipped (its report kept), the one in progress goes on where it stood, and
/// the stage's own numbers (values: what a skipped step had computed) come back. Every phase starts from
/// a State loaded into a new Simulation, and every checkpoint within a phase reloads the saved state, so
/// that a run that never stopped and a resumed one take the same path.
class PhaseChain {
public:
    PhaseChain(const StageCheckpoints& checkpoints, PhaseControl control);

    enum class Start {
        Done,     ///< it had ended before the checkpoint the run resumed from
        Fresh,    ///< it starts now: set it up and run it
        Continue  ///< the checkpoint fell within it: state() is where it stood, set up already
    };
    /// Begin the next phase. `limitKey`: the dictionary key of its time limit ("relax.maxTime"); a phase
    /// that had ended at that limit before the checkpoint is not skipped when the resume raised the key
    /// (StageCheckpoints::raisedLimits): the run would not be the one the new limit gives, an InputError.
    Start begin(const std::string& name, const std::string& limitKey = {});
    /// Resumed and no phase has started yet: state() is what the first phase not done starts or goes on from.
    bool resuming() const { return resuming_; }
    const core::State& state() const { return resumeState_; }
    /// Simulated time at which the phase begun last started [s].
    double phaseStart() const { return phaseStart_; }

    /// Run the phase begun on `sim` to its criterion (runPhase, with the chain's checkpoints; only at its
    /// end without checkpointsWithin).
    PhaseReport run(core::Simulation& sim, double ratioTarget, double maxTime, const std::function<void()>& everyCheck = {},
                    const PhaseCondition& ready = {}, bool waitForKineticDecay = true, bool checkpointsWithin = true);
    /// The creep criterion of the phases run from now on (PhaseControl::creepSpeed; 0: off).
    void setCreepCriterion(double speed, double window, double ratioCap);
    /// PhaseControl::creepTimeScale of the phases run from now on.
    void setCreepTimeScale(double simulatedPerReal);
    /// The creep's mass centre without clump `clump` (PhaseControl::creepExceptClump); -1: with every body.
    void setCreepExcept(int clump, const std::string& name);
    /// How many phases have begun (done ones included).
    std::size_t begun() const { return names_.size(); }
    /// The report of a phase begun that does not step (placement).
    void record(PhaseReport report);
    /// The phase begun has ended with `state`: the checkpoint at its end.
    void end(const core::State& state);

    std::map<std::string, std::vector<double>>& values() { return values_; }
    /// Where the checkpoint resumed from was read, for errors.
    const std::string& resumeSource() const { return checkpoints_.resumeSource; }
    const std::vector<PhaseReport>& reports() const { return reports_; }

private:
    void checkpoint(const core::State& state, const PhaseResume* within);

    StageCheckpoints checkpoints_;
    PhaseControl control_;
    std::vector<PhaseReport> reports_;
    std::vector<std::string> names_; ///< of the phases begun
    std::map<std::string, std::vector<double>> values_;
    core::State resumeState_;
    std::optional<PhaseResume> within_; ///< the checkpoint resumed from fell within a phase
    bool resuming_ = false;
    double phaseStart_ = 0;
    int count_ = 0;
};

/// The one number under `key` of a chain's values; an InputError naming `source` (the checkpoint) when
/// there is none.
double valueOf(const std::map<std::string, std::vector<double>>& values, const std::string& key, const std::string& source);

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
/// `staysBonded` (when given) keeps the clusters whose mass centre (moved into the base period) it accepts
/// as bonded spheres: a breakage zone, with rigid particles outside it.
RigidForm clustersToClumps(const core::State& clusters, const std::function<bool(const Vec3&)>& staysBonded = {});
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
/// One body that the bed's criteria hardly see (one body among thousands of stones, whose motion the
/// bed's sums of forces and energy dilute) and that must be at rest too: the speed of its fastest point
/// below `limit`.
struct BodyAtRest {
    std::string name; ///< in the progress lines
    std::function<double(const core::Simulation&)> speed; ///< [m/s]
    double limit = 0.0; ///< [m/s]
    int clump = -1;     ///< the body's clump: left out of the bed's creep (PhaseControl::creepExceptClump)
    explicit operator bool() const { return static_cast<bool>(speed); }
};

/// The same as phases "relax" and "bonds" of `chain`, checkpointed and resumable; `start` is asked for the
/// bed only when the relaxation begins afresh. A density-scaled main phase is checkpointed at its end
/// only: its state holds the scaled masses, not their scale. `atRest`, where given, must also hold for
/// either phase to end (one body the bed's criteria hardly see, such as a sleeper).
RelaxOutcome relaxBed(const std::function<core::State()>& start, bool rigidParticles, double timeStepSafety, double ratio,
                      double maxTime, double stepFactor, bool waitForKineticDecay, PhaseChain& chain,
                      const BodyAtRest& atRest = {});

} // namespace bdem::ballast
