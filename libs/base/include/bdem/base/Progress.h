#pragma once
// Progress lines for long runs, printed at a steady wall-clock interval rather than every N steps, so a
// slow machine does not flood the log and a fast one does not go silent. The speed and ETA are those of
// the last minute or so, not of the whole run: a run that was stopped for an hour (SIGSTOP, a suspended
// machine) or slowed by a neighbour shows its present pace again a window later.

#include "bdem/base/Log.h"

#include <deque>
#include <string>

namespace bdem {

class Progress {
public:
    /// @param stage    name printed at the start of each line (e.g. "rain")
    /// @param total    total work units (steps); 0 if unknown (no ETA then)
    /// @param interval seconds between lines
    /// @param alreadyDone units done before this run (a resumed one): the speed and ETA count only this
    ///                    run's work over this run's time
    Progress(std::string stage, double total, double interval = 5.0, double alreadyDone = 0.0);
    /// Report that `done` units are complete; prints a line when the interval has passed or `force`.
    /// `details` is appended (e.g. "t = 0.12 s  Ek = 3.1 J  ratio = 0.02").
    void update(double done, const std::string& details, bool force = false);
    /// As `update`, at the clock reading `now` (seconds since construction): what the tests drive.
    void updateAt(double now, double done, const std::string& details, bool force = false);
    /// A work bound that is re-estimated as the run goes (a phase capped in simulated time, whose step
    /// shrinks as contacts form) and that the run may stop short of: the line then reads "of at most
    /// N", and its ETA is the time to that bound.
    void setBound(double total) {
        total_ = total;
        bound_ = true;
    }
    double elapsed() const { return clock_.seconds(); }
    /// The span of wall time the speed is measured over: 12 print intervals, at least a minute.
    double speedWindow() const { return window_; }

private:
    std::string stage_;
    double total_;
    bool bound_ = false;
    double alreadyDone_;
    double interval_;
    double window_;
    double lastPrint_ = -1e300;
    struct Sample {
        double time;
        double done;
    };
    /// the printed lines' (time, done) within the window, and the newest one before it as its start
    std::deque<Sample> samples_;
    Stopwatch clock_;
};

/// The simulation work this process has done, in sphere-steps (spheres x steps, summed over every
/// simulation): the machine-independent cost of a run that the fidelity study compares. The engine adds
/// to it; the tool runtime prints it at the end of the log.
void addSphereSteps(double sphereSteps);
double sphereStepsDone();

/// Where the engine's step loop spends its time, summed over every simulation of this process. Timing
/// is off until a program turns it on (the tools and the benchmarks do): a clock read costs about 30 ns,
/// which is nothing beside a bed's step but a large share of a two-sphere test's.
enum class Phase {
    PairForces,   ///< sphere pairs, intact bonds and wall contacts (one kernel)
    MirrorPairs,  ///< pairs with images through symmetry planes
    Integrate,    ///< each sphere's sum over its pairs, and the free spheres' integration
    Clumps,       ///< rigid bodies (ballast clumps and the sleeper)
    Walls,        ///< wall motion and servo walls
    Rebuild,      ///< neighbour lists and the step limit after them
    Loads,        ///< the prescribed loads on clumps
    Guards,       ///< stability guards and the energy ledger
    Count
};
void setPhaseTiming(bool on);
bool phaseTiming();
void addPhaseSeconds(Phase phase, double seconds);
double phaseSeconds(Phase phase);
const char* phaseName(Phase phase);
/// "pair forces 71.0 %, gather and integrate 17.0 %, ..., outside the step loop 3.0 %" of `wallSeconds`,
/// largest first.
std::string phaseShares(double wallSeconds);

/// "1 h 02 min", "3 min 12 s", "14.2 s".
std::string formatDuration(double seconds);

} // namespace bdem
