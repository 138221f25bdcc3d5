#pragma once
// The load tests on a placed sleeper.
//
// Cyclic loading (runCyclic): a vertical force at each of the four fastener points, the reference
// study's F(t) = F0 (-1 - sin(2 pi f t - pi/2)) (downward negative: zero at every whole cycle, -2 F0 at
// every half cycle) or a tabulated spectrum, with the sleeper held as the rails hold it and local damping 0.157. Time series,
// settlement at the unloaded point of every cycle, monitor particles, snapshots and checkpoints.
//
// Lateral push (pushLateral): the sleeper driven along its length at a constant rate, rotation and the
// cross-track motion held, the vertical motion free or held; the ballast's resistance split by the face
// of the sleeper it acts on.

#include "bdem/ballast/Sleeper.h"
#include "bdem/core/Simulation.h"
#include "bdem/core/State.h"

#include <functional>
#include <map>
#include <string>
#include <limits>
#include <vector>

namespace bdem::ballast {

/// Force on each fastener against the time since loading began [N], downward negative.
class FastenerLoad {
public:
    /// F(t) = amplitude * (-1 - sin(2 pi f t - pi/2)).
    static FastenerLoad sine(double amplitude, double frequency);
    /// Linear interpolation in (time, force) rows, times strictly increasing from >= 0; before the first
    /// row the first force, after the last the last one.
    static FastenerLoad table(std::vector<double> times, std::vector<double> forces);
    double operator()(double t) const;
    bool tabulated() const { return !times_.empty(); }
    double tableEnd() const { return times_.empty() ? 0.0 : times_.back(); }
    double amplitude() const { return amplitude_; } ///< F0 of the formula [N]

private:
    double amplitude_ = 0, frequency_ = 0;
    std::vector<double> times_, forces_;
};

/// constant/load.csv: a header line, then rows "time [s], force per fastener [N]". InputError naming
/// the file and row for a row that is not two numbers, times out of order, or a non-finite value.
FastenerLoad readLoadTable(const std::string& text, const std::string& where);

struct CyclicSettings {
    double frequency = 20.0; ///< sets the cycle length (also with a table) [Hz]
    FastenerLoad load = FastenerLoad::sine(70e3, frequency); ///< per fastener: 70 kN, the reference study's
    int cycles = 100;
    /// The sleeper's degrees of freedom during the load (core::DofMask). The default is what the rails
    /// fastened to it leave: no motion along or across the track, no turning about its own long axis or
    /// about the vertical; it sinks and tilts about the track axis (a hanging end) freely. FreeDofs lets
    /// it move as a loose block, which a sleeper narrower than it is tall does by rolling over.
    unsigned sleeperDofs = core::FixX | core::FixY | core::HoldRotationX | core::HoldRotationZ;
    double damping = std::numeric_limits<double>::quiet_NaN(); ///< no default: runCyclic's run.damping is the one
    double timeStepSafety = 0.5;
    int samplesPerCycle = 50;
    int snapshotEvery = 10;   ///< cycles; 0: none but the first and last
    int checkpointEvery = 10; ///< cycles; 0: none
    std::vector<Vec3> monitors; ///< the cluster nearest each point is followed
    int threads = 1;
    double progressInterval = 5.0;
    std::string progressLabel = "cycles"; ///< the progress line's stage name (the creep baseline has its own)
    /// A breakage zone: only the clusters whose mass centre (in the base period) this accepts stay bonded
    /// and breakable; the others run as rigid clumps of the same spheres and mass, their bonds dormant,
    /// and come back as the clusters they were in the final state. Empty: every particle breakable.
    std::function<bool(const Vec3&)> breakable;
};

/// Column layouts of the record's tables (name, SI unit).
struct NamedColumn {
    const char* name;
    const char* unit;
};
const std::vector<NamedColumn>& cyclicSampleColumns();
const std::vector<NamedColumn>& cyclicCycleColumns();
const std::vector<NamedColumn>& cyclicMonitorColumns();

/// Everything a cyclic run has measured so far, and where it began; a checkpoint stores it beside the
/// engine state so a resumed run writes the same tables as one that never stopped.
struct CyclicRecord {
    double startTime = 0;
    Vec3 startCentroid = Vec3::Zero();
    core::Quat startOrientation = core::Quat::Identity();
    double startTension = 0, startShear = 0; ///< bonds already broken before loading
    int cyclesDone = 0;
    std::vector<int> monitorGroups; ///< cluster followed by each monitor
    /// With a breakage zone: what each clump of the running state goes back to at the end (the rigid
    /// form's clump templates); empty without one.
    std::vector<int> rigidForm;
    std::vector<std::vector<double>> samples, cycles, monitors;

    /// As numbers for StateExtras, and back; InputError naming `where` when they do not fit together.
    void store(std::map<std::string, std::vector<double>>& numbers) const;
    static CyclicRecord load(const std::map<std::string, std::vector<double>>& numbers, const std::string& where);
    static bool present(const std::map<std::string, std::vector<double>>& numbers);
};

/// What the tool does with the run's intermediate states (files, in the tool).
class CyclicOutput {
public:
    virtual ~CyclicOutput() = default;
    /// At cycle 0 (before loading), every snapshotEvery cycles and at the end.
    virtual void snapshot(int cycle, const core::Simulation& sim) = 0;
    /// Every checkpointEvery cycles before the end: the state to resume from and the record so far.
    virtual void checkpoint(int cycle, const core::State& state, const CyclicRecord& record) = 0;
};

/// The cluster whose mass centre is nearest each point; InputError (naming `where`) when there are no
/// clusters.
std::vector<int> nearestClusters(const core::State& state, int sleeperClump, const std::vector<Vec3>& points,
                                 const std::string& where);

/// Run (or continue, when record.cyclesDone > 0) the cyclic load test on `state`. Returns the final
/// state; `record` holds every table. NumericalError from the engine's guards stops it with its
/// diagnostic.
core::State runCyclic(const core::State& state, const SleeperRecord& sleeper, const CyclicSettings& settings,
                      CyclicRecord& record, CyclicOutput& output);

/// Mean, largest and smallest force over the touching contacts between different ballast particles.
struct BallastForceStatistics {
    std::size_t contacts = 0;
    double mean = 0, max = 0, min = 0; ///< [N]
};
BallastForceStatistics ballastContactForces(const core::Simulation& sim, int sleeperClump);

// ---- lateral push -------------------------------------------------------------------------------------

struct LateralSettings {
    double rate = 0.01;               ///< [m/s]
    double finalDisplacement = 0.004; ///< [m]
    double reportAt = 0.002;          ///< [m]
    double reportWindow = 0.0004;     ///< the reported value is the mean over this span around reportAt [m]
    double damping = 0.7;
    bool verticalFree = true;
    double timeStepSafety = 0.5;
    int samples = 200; ///< over the final displacement
    /// The ballast particles as rigid clumps during the push (their bonds dormant, so none breaks): a
    /// particle is one body instead of one per sphere and the bond modes no longer limit the step. For
    /// pushes where breakage is not measured; the written state has the clusters back.
    bool rigidParticles = false;
    int checkpointEvery = 50; ///< samples; 0: none
    int threads = 1;
    double progressInterval = 5.0;
};

/// Resistance of the ballast to the push (opposing it, positive), by the face it acts on [N].
struct LateralSample {
    double displacement = 0;      ///< along the push [m]
    double verticalDisplacement = 0; ///< sleeper centroid, up positive [m]
    double total = 0;             ///< from the sleeper's whole contact force
    double base = 0, crib = 0, shoulder = 0, top = 0;
    /// total - (base + crib + shoulder + top): contacts no face claims (walls); zero when the split is
    /// complete.
    double other() const { return total - (base + crib + shoulder + top); }
};

/// What a push has measured so far and where it began; a checkpoint stores it beside the engine state
/// so a resumed push writes the same tables as one that never stopped.
struct LateralRecord {
    double startTime = 0;
    Vec3 startCentroid = Vec3::Zero();
    std::int64_t firstStep = 0;
    std::vector<LateralSample> samples;

    /// As numbers for StateExtras, and back; InputError naming `where` when they do not fit together.
    void store(std::map<std::string, std::vector<double>>& numbers) const;
    static LateralRecord load(const std::map<std::string, std::vector<double>>& numbers, const std::string& where);
};

/// What the tool does with a checkpoint of the push (files, in the tool).
class LateralOutput {
public:
    virtual ~LateralOutput() = default;
    /// Every checkpointEvery samples before the last: the state to resume from and the record so far.
    virtual void checkpoint(int sample, const core::State& state, const LateralRecord& record) = 0;
};

struct LateralResult {
    std::vector<LateralSample> samples;
    LateralSample atReport; ///< mean of the samples within the report window
    std::size_t samplesInWindow = 0;
    std::int64_t steps = 0;
    core::State state;
};

/// The push from `state` (the input stage's bed). To continue a push, `resumeFrom` is the checkpoint's
/// state and `record` its record; `output` (may be null) receives the checkpoints.
LateralResult pushLateral(const core::State& state, const SleeperRecord& sleeper, const LateralSettings& settings,
                          LateralRecord& record, LateralOutput* output = nullptr, const core::State* resumeFrom = nullptr);
/// A push from the start, without checkpoints.
LateralResult pushLateral(const core::State& state, const SleeperRecord& sleeper, const LateralSettings& settings);

} // namespace bdem::ballast
