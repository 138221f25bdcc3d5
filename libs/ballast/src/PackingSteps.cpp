#include "PackingSteps.h"

#include "bdem/base/Error.h"
#include "bdem/base/Log.h"
#include "bdem/base/Progress.h"
#include "bdem/base/Random.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <numbers>
#include <map>
#include <type_traits>

namespace bdem::ballast {

using core::Mat3;
using core::Quat;

/// A uniformly distributed random rotation (normalised 4-d Gaussian).
Quat randomRotation(Random& rng) {
    Quat q(rng.normal(), rng.normal(), rng.normal(), rng.normal());
    return q.normalized();
}

/// Exact mass properties of non-overlapping equal spheres.
core::MassProperties clusterMassProperties(const std::vector<Vec3>& centres, double radius, double density) {
    core::MassProperties total;
    for (const Vec3& c : centres) total.centroid += c;
    total.centroid /= static_cast<double>(centres.size());
    for (const Vec3& c : centres) {
        const core::MassProperties one = core::solidSphere(c, radius, density);
        const Vec3 d = c - total.centroid;
        total.mass += one.mass;
        total.volume += one.volume;
        total.inertia += one.inertia + one.mass * (d.squaredNorm() * Mat3::Identity() - d * d.transpose());
    }
    return total;
}

bool SphereHash::overlaps(const Vec3& x, double r) const {
        const auto c = cellOf(x);
        for (int dz = -1; dz <= 1; ++dz)
            for (int dy = -1; dy <= 1; ++dy)
                for (int dx = -1; dx <= 1; ++dx) {
                    const auto it = cells_.find(key(c[0] + dx, c[1] + dy, c[2] + dz));
                    if (it == cells_.end()) continue;
                    for (const auto& [y, ry] : it->second)
                        if ((y - x).squaredNorm() < (r + ry) * (r + ry)) return true;
                }
        return false;
}

void SphereHash::insert(const Vec3& x, double r) {
        const auto c = cellOf(x);
        cells_[key(c[0], c[1], c[2])].emplace_back(x, r);
}

std::array<long, 3> SphereHash::cellOf(const Vec3& x) const {
        return {static_cast<long>(std::floor(x.x() / cell_)), static_cast<long>(std::floor(x.y() / cell_)),
                static_cast<long>(std::floor(x.z() / cell_))};
}

std::uint64_t SphereHash::key(long x, long y, long z) {
        return (static_cast<std::uint64_t>(x + (1 << 20)) << 42) ^ (static_cast<std::uint64_t>(y + (1 << 20)) << 21) ^
               static_cast<std::uint64_t>(z + (1 << 20));
}

namespace {
std::string phaseDetails(core::Simulation& sim, double ratio, const PhaseCondition& ready) {
    char text[200];
    std::snprintf(text, sizeof text, "t = %.4g s  Ek = %.3g J  ratio = %.3g  dt = %.3g s", sim.time(),
                  sim.energy().kinetic, ratio, sim.timeStep());
    return ready.describe ? text + ("  " + ready.describe()) : std::string(text);
}

} // namespace

std::string creepOutlook(double previous, double current, double limit, double window) {
    if (!(std::abs(current) >= limit) || !std::isfinite(previous) || previous == 0) return {};
    const double fall = std::abs(current) / std::abs(previous);
    if (!(fall < 1)) return "; not falling since the window before";
    const double windows = std::ceil(std::log(limit / std::abs(current)) / std::log(fall));
    // a forecast from two windows: two digits say all it knows
    char text[160];
    std::snprintf(text, sizeof text, "; falling as from the window before (to %.2g of it), below the limit in about %.0f more windows (%.2g s)",
                  fall, windows, windows * window);
    return text;
}

PhaseReport runPhase(core::Simulation& sim, const std::string& name, double ratioTarget, double maxTime,
                     const PhaseControl& settings, const std::function<void()>& everyCheck,
                     const PhaseCondition& ready, bool waitForKineticDecay) {
    PhaseReport report;
    report.name = name;
    Stopwatch clock;
    const PhaseResume* resume = settings.resume;
    const double start = resume ? resume->startTime : sim.time();
    const std::int64_t firstStep = resume ? resume->firstStep : sim.stepCount();
    const double wallBefore = resume ? resume->wallTime : 0.0;
    const double expectedSteps = maxTime / sim.timeStep();
    Progress progress(name, expectedSteps, settings.progressInterval, static_cast<double>(sim.stepCount() - firstStep));
    double ratio = INFINITY, peakKinetic = resume ? resume->peakKinetic : 0.0;
    const bool watchCreep = settings.creepSpeed > 0;
    double windowStart = resume ? resume->creepWindowStart : sim.time();
    const auto creepHeight = [&] { return sim.freeMassCentre(settings.creepExceptClump).z(); };
    const std::string centre =
        settings.creepExceptName.empty() ? "mass centre" : "mass centre without the " + settings.creepExceptName;
    double windowHeight = resume ? resume->creepWindowHeight : creepHeight();
    int calmWindows = resume ? resume->calmWindows : 0;
    const bool checkpoints = settings.checkpointEvery > 0 && settings.checkpoint;
    bool stillMoving = false; // at the last check: the kinetic energy above kineticDecay of its peak
    while (sim.time() - start < maxTime) {
        sim.step(settings.checkInterval);
        if (everyCheck) everyCheck();
        ratio = sim.particleUnbalancedForceRatio();
        // A bed that is still springing back can show a small ratio (its interior is squeezed evenly), so
        // the motion must also have died down from its peak in this phase.
        const double kinetic = sim.energy().kinetic;
        peakKinetic = std::max(peakKinetic, kinetic);
        // The phase is capped in simulated time and its step shrinks as the contacts form, so the step
        // count of that cap is estimated again at every check.
        const auto stepsDone = static_cast<double>(sim.stepCount() - firstStep);
        progress.setBound(stepsDone + std::max(0.0, maxTime - (sim.time() - start)) / sim.timeStep());
        progress.update(stepsDone, phaseDetails(sim, ratio, ready));
        // The creep is measured over whole windows, not from the velocities: rattlers and the bed's
        // elastic ringing move the mass centre back and forth, a creeping slope moves it down.
        bool creepCalm = false;
        if (watchCreep && sim.time() - windowStart >= settings.creepWindow * settings.creepTimeScale) {
            const double height = creepHeight();
            const double creepBefore = report.creepSpeed; // NaN in the first window after a start or a resume
            report.creepSpeed = (windowHeight - height) / (sim.time() - windowStart) * settings.creepTimeScale;
            const bool calmWindow = std::abs(report.creepSpeed) < settings.creepSpeed && ratio < settings.creepRatio;
            calmWindows = calmWindow ? calmWindows + 1 : 0;
            // each window in the log: how fast a bed comes to rest decides whether a long relaxation is
            // worth waiting for, and the last window alone does not show that
            Log::instance().line(name + ": creep window to t = " + formatNumber(sim.time()) + " s: " + centre + " sank " +
                                 formatNumber(report.creepSpeed) + " m/s (at rest below " + formatNumber(settings.creepSpeed) +
                                 "), ratio " + formatNumber(ratio) + " (below " + formatNumber(settings.creepRatio) + "), " +
                                 std::to_string(calmWindows) + " of " + std::to_string(settings.creepWindows) + " calm windows" +
                                 creepOutlook(creepBefore, report.creepSpeed, settings.creepSpeed, sim.time() - windowStart) +
                                 (settings.creepTimeScale != 1.0 ? "; the speed at the real masses, " + formatNumber(settings.creepTimeScale) +
                                                                       " times the simulated one"
                                                                 : std::string()));
            windowStart = sim.time();
            windowHeight = height;
            creepCalm = calmWindows >= settings.creepWindows;
        }
        const bool calm = !waitForKineticDecay || kinetic <= settings.kineticDecay * peakKinetic;
        stillMoving = !calm;
        if ((ratio < ratioTarget && calm) || creepCalm) {
            if (!ready || ready.holds()) {
                report.converged = true;
                report.atRestByCreep = !(ratio < ratioTarget && calm);
                break;
            }
        }
        const std::int64_t checks = (sim.stepCount() - firstStep) / settings.checkInterval;
        if (checkpoints && checks % settings.checkpointEvery == 0 && sim.time() - start < maxTime)
            settings.checkpoint(sim, PhaseResume{start, firstStep, peakKinetic, wallBefore + clock.seconds(), windowStart,
                                                 windowHeight, calmWindows});
    }
    progress.update(static_cast<double>(sim.stepCount() - firstStep), phaseDetails(sim, ratio, ready), true);
    report.steps = sim.stepCount() - firstStep;
    report.simulatedTime = sim.time() - start;
    report.wallTime = wallBefore + clock.seconds();
    report.finalRatio = ratio;
    std::string how = report.converged ? "reached" : "did not reach";
    how += " ratio " + formatNumber(ratioTarget);
    if (report.atRestByCreep)
        how = "at rest by creep (" + centre + " sinking " + formatNumber(report.creepSpeed) + " m/s, below " +
              formatNumber(settings.creepSpeed) + " m/s over " + std::to_string(settings.creepWindows) + " windows of " +
              formatNumber(settings.creepWindow) + " s with the ratio below " + formatNumber(settings.creepRatio) +
              "; ratio " + formatNumber(ratio) + ", above the target " + formatNumber(ratioTarget) + ")";
    else if (!report.converged && watchCreep)
        how += " nor creep below " + formatNumber(settings.creepSpeed) + " m/s (last window " + formatNumber(report.creepSpeed) + " m/s)";
    if (!report.converged && ratio < ratioTarget && stillMoving)
        how += " (the ratio " + formatNumber(ratio) + " is below it, but the kinetic energy had not fallen to " +
               formatNumber(settings.kineticDecay) + " of its peak)";
    const int threads = sim.settings().threads;
    Log::instance().line(name + ": " + how + " after " + std::to_string(report.steps) + " steps, " +
                         formatNumber(report.simulatedTime) + " s simulated, " + formatDuration(report.wallTime) + " on " +
                         std::to_string(threads) + (threads == 1 ? " thread" : " threads"));
    return report;
}

namespace {
// A report as numbers: steps, simulated time, wall time, final ratio, converged, creep speed, at rest by creep.
constexpr std::size_t kReportWidth = 7;
constexpr const char* kReportsKey = "chain.reports";
// startTime, firstStep, peakKinetic, wallTime, creepWindowStart, creepWindowHeight, calmWindows
constexpr const char* kWithinKey = "chain.within";
constexpr std::size_t kWithinWidth = 7;
constexpr const char* kCountKey = "chain.checkpoints";
constexpr const char* kValuePrefix = "chain.value.";

const std::vector<double>& recordEntry(const CheckpointRecord& record, const std::string& key, std::size_t width,
                                       const std::string& source) {
    const auto it = record.find(key);
    if (it == record.end() || (width > 0 && it->second.size() % width != 0))
        throw InputError(source + ": the checkpoint's record has no valid '" + key +
                         "'; it was not written by this stage's tool. Start again with -overwrite");
    return it->second;
}
} // namespace

double valueOf(const std::map<std::string, std::vector<double>>& values, const std::string& key, const std::string& source) {
    const auto it = values.find(key);
    if (it == values.end() || it->second.size() != 1)
        throw InputError(source + ": the checkpoint's record has no '" + key + "'; start again with -overwrite");
    return it->second[0];
}

PhaseChain::PhaseChain(const StageCheckpoints& checkpoints, PhaseControl control)
    : checkpoints_(checkpoints), control_(std::move(control)) {
    if (!checkpoints.resumeState || !checkpoints.resumeRecord) return;
    const CheckpointRecord& record = *checkpoints.resumeRecord;
    const std::string& source = checkpoints.resumeSource;
    const std::vector<double>& reports = recordEntry(record, kReportsKey, kReportWidth, source);
    for (std::size_t k = 0; k < reports.size(); k += kReportWidth) {
        PhaseReport r;
        r.steps = static_cast<std::int64_t>(reports[k]);
        r.simulatedTime = reports[k + 1];
        r.wallTime = reports[k + 2];
        r.finalRatio = reports[k + 3];
        r.converged = reports[k + 4] != 0;
        r.creepSpeed = reports[k + 5];
        r.atRestByCreep = reports[k + 6] != 0;
        reports_.push_back(r);
    }
    const std::vector<double>& within = recordEntry(record, kWithinKey, 0, source);
    if (within.size() == kWithinWidth)
        within_ = PhaseResume{within[0], static_cast<std::int64_t>(within[1]), within[2], within[3], within[4], within[5],
                              static_cast<int>(within[6])};
    else if (!within.empty())
        throw InputError(source + ": the checkpoint's '" + std::string(kWithinKey) + "' has " +
                         std::to_string(within.size()) + " numbers where 0 or " + std::to_string(kWithinWidth) +
                         " belong; start again with -overwrite");
    count_ = static_cast<int>(recordEntry(record, kCountKey, 1, source).at(0));
    const std::string prefix = kValuePrefix;
    for (const auto& [key, numbers] : record)
        if (key.compare(0, prefix.size(), prefix) == 0) values_[key.substr(prefix.size())] = numbers;
    resumeState_ = *checkpoints.resumeState;
    resuming_ = true;
}

PhaseChain::Start PhaseChain::begin(const std::string& name, const std::string& limitKey) {
    const std::size_t index = names_.size();
    names_.push_back(name);
    if (index < reports_.size()) {
        reports_[index].name = name;
        if (!reports_[index].converged && checkpoints_.raisedLimits.count(limitKey))
            throw InputError("-resume: the " + name + " phase ended at its time limit before the checkpoint " +
                             checkpoints_.resumeSource + ", and " + limitKey +
                             " is raised now: with it the phase would have gone on. Resume with " + limitKey +
                             " as it was, or start again with -overwrite");
        return Start::Done;
    }
    resuming_ = false;
    if (within_)
        Log::instance().line(name + ": goes on from the checkpoint at t = " + formatNumber(resumeState_.time) + " s, " +
                             std::to_string(resumeState_.steps - within_->firstStep) + " steps into the phase");
    return within_ ? Start::Continue : Start::Fresh;
}

PhaseReport PhaseChain::run(core::Simulation& sim, double ratioTarget, double maxTime, const std::function<void()>& everyCheck,
                            const PhaseCondition& ready, bool waitForKineticDecay, bool checkpointsWithin) {
    PhaseControl control = control_;
    if (!checkpointsWithin) control.checkpointEvery = 0;
    const std::optional<PhaseResume> resume = within_;
    within_.reset();
    control.resume = resume ? &*resume : nullptr;
    phaseStart_ = resume ? resume->startTime : sim.time();
    control.checkpoint = [this](core::Simulation& running, const PhaseResume& where) {
        const core::State saved = running.saveState();
        checkpoint(saved, &where);
        running.loadState(saved);
    };
    PhaseReport report = runPhase(sim, names_.back(), ratioTarget, maxTime, control, everyCheck, ready, waitForKineticDecay);
    reports_.push_back(report);
    return report;
}

void PhaseChain::setCreepCriterion(double speed, double window, double ratioCap) {
    control_.creepSpeed = speed;
    control_.creepWindow = window;
    control_.creepRatio = ratioCap;
}

void PhaseChain::setCreepTimeScale(double simulatedPerReal) { control_.creepTimeScale = simulatedPerReal; }

void PhaseChain::setCreepExcept(int clump, const std::string& name) {
    control_.creepExceptClump = clump;
    control_.creepExceptName = clump >= 0 ? name : std::string();
}

void PhaseChain::record(PhaseReport report) {
    report.name = names_.back();
    reports_.push_back(report);
}

void PhaseChain::end(const core::State& state) { checkpoint(state, nullptr); }

void PhaseChain::checkpoint(const core::State& state, const PhaseResume* within) {
    if (!checkpoints_.sink) return;
    CheckpointRecord record;
    std::vector<double>& reports = record[kReportsKey];
    for (const PhaseReport& r : reports_)
        reports.insert(reports.end(), {static_cast<double>(r.steps), r.simulatedTime, r.wallTime, r.finalRatio,
                                       r.converged ? 1.0 : 0.0, r.creepSpeed, r.atRestByCreep ? 1.0 : 0.0});
    record[kWithinKey] = within ? std::vector<double>{within->startTime, static_cast<double>(within->firstStep),
                                                      within->peakKinetic, within->wallTime, within->creepWindowStart,
                                                      within->creepWindowHeight, static_cast<double>(within->calmWindows)}
                                : std::vector<double>{};
    record[kCountKey] = {static_cast<double>(++count_)};
    for (const auto& [key, numbers] : values_) record[kValuePrefix + key] = numbers;
    checkpoints_.sink->checkpoint(count_, state, record);
}

double topOfBed(const core::Simulation& sim) {
    double top = 0;
    for (std::size_t s = 0; s < sim.sphereCount(); ++s) top = std::max(top, sim.positions()[s].z() + sim.radii()[s]);
    return top;
}

core::State clumpsToClusters(const core::State& in, const std::vector<ClusterTemplate>& templates,
                             const std::vector<int>& clumpTemplate, double density, const core::BondStrength& strength) {
    core::State s = in;
    std::vector<int> newIndex(in.clumpMass.size(), -1);
    int kept = 0;
    for (std::size_t c = 0; c < in.clumpMass.size(); ++c) {
        if (clumpTemplate[c] == kKeepRigid) {
            newIndex[c] = kept++;
            continue;
        }
        const bool addBonds = clumpTemplate[c] >= 0; // else its bonds are in the table already, dormant
        if (addBonds)
            for (int k = in.clumpBegin[c]; k < in.clumpEnd[c]; ++k) s.materials[s.material[k]].density = density;
        const Mat3 rotation = in.clumpOrientation[c].toRotationMatrix();
        for (int k = in.clumpBegin[c]; k < in.clumpEnd[c]; ++k) {
            const double r = s.radius[k];
            const double rho = addBonds ? density : s.materials[s.material[k]].density;
            const double mass = rho * 4.0 / 3.0 * std::numbers::pi * r * r * r;
            const Vec3 arm = rotation * in.memberOffset[k];
            s.velocity[k] = in.clumpVelocity[c] + in.clumpSpin[c].cross(arm);
            s.spin[k] = in.clumpSpin[c];
            s.mass[k] = mass;
            s.inverseMass[k] = 1.0 / mass;
            s.inverseInertia[k] = 1.0 / (0.4 * mass * r * r);
            s.clump[k] = -1;
            s.memberOffset[k] = Vec3::Zero();
            s.dofs[k] = core::FreeDofs;
        }
        if (!addBonds) continue;
        const ClusterTemplate& t = templates[clumpTemplate[c]];
        for (const auto& [a, b] : t.bonds) {
            core::Bond bond;
            bond.i = in.clumpBegin[c] + a;
            bond.j = in.clumpBegin[c] + b;
            bond.strength = strength;
            s.bonds.push_back(bond);
        }
    }
    // the clump tables keep the rigid ones only; their members keep their sphere indices
    std::vector<bool> keepClump(in.clumpMass.size());
    for (std::size_t c = 0; c < keepClump.size(); ++c) keepClump[c] = newIndex[c] >= 0;
    core::keepClumpRows(s, keepClump);
    std::fill(s.clumpDampingAcc.begin(), s.clumpDampingAcc.end(), 0.0);
    std::fill(s.clumpWorkAcc.begin(), s.clumpWorkAcc.end(), 0.0);
    // The neighbour list is rebuilt with the bonds in it; the ledger starts afresh from here.
    s.prepared = false;
    core::clearLedger(s);
    return s;
}

RigidForm clustersToClumps(const core::State& in, const std::function<bool(const Vec3&)>& staysBonded) {
    RigidForm form;
    core::State& s = form.state;
    s = in;
    form.clumpTemplate.assign(in.clumpMass.size(), kKeepRigid);
    // groups of free spheres, their sphere range and whether every bond inside is intact
    struct Range {
        int first = -1, last = -1, count = 0;
        bool intact = true;
    };
    std::map<int, Range> groups;
    for (std::size_t k = 0; k < in.radius.size(); ++k) {
        if (in.clump[k] >= 0 || in.group[k] < 0 || in.dofs[k] != core::FreeDofs) continue;
        Range& r = groups[in.group[k]];
        if (r.first < 0) r.first = static_cast<int>(k);
        r.last = static_cast<int>(k);
        ++r.count;
    }
    for (const core::Bond& b : in.bonds) {
        if (in.group[b.i] != in.group[b.j]) continue;
        const auto it = groups.find(in.group[b.i]);
        if (it != groups.end() && b.state != core::BondState::Intact) it->second.intact = false;
    }
    for (const auto& [group, r] : groups) {
        if (!r.intact || r.count < 2 || r.last - r.first + 1 != r.count) continue; // stays bonded spheres
        core::MassProperties props;
        Vec3 momentum = Vec3::Zero();
        for (int k = r.first; k <= r.last; ++k) {
            const double m = in.mass[k];
            props.mass += m;
            props.centroid += m * in.position[k];
            momentum += m * in.velocity[k];
        }
        props.centroid /= props.mass;
        if (staysBonded && staysBonded(in.settings.wrapped(props.centroid))) continue;
        for (int k = r.first; k <= r.last; ++k) {
            const core::MassProperties one = core::solidSphere(in.position[k], in.radius[k], in.mass[k] / (4.0 / 3.0 * std::numbers::pi * std::pow(in.radius[k], 3)));
            const Vec3 d = in.position[k] - props.centroid;
            props.inertia += one.inertia + one.mass * (d.squaredNorm() * Mat3::Identity() - d * d.transpose());
        }
        const core::PrincipalAxes axes = core::principalAxes(props.inertia);
        const int c = static_cast<int>(s.clumpMass.size());
        for (int k = r.first; k <= r.last; ++k) {
            s.clump[k] = c;
            s.memberOffset[k] = axes.axes.transpose() * (in.position[k] - props.centroid);
            s.mass[k] = props.mass;
            s.inverseMass[k] = 0.0;
            s.inverseInertia[k] = 0.0;
        }
        // near equilibrium the particles hardly turn: linear momentum is kept, spin is dropped
        core::appendRow(s, core::Table::Clumps);
        s.clumpPosition[c] = props.centroid;
        s.clumpVelocity[c] = momentum / props.mass;
        s.clumpInertia[c] = axes.moments;
        s.clumpOrientation[c] = core::Quat(axes.axes).normalized();
        s.clumpMass[c] = props.mass;
        s.clumpDofs[c] = core::FreeDofs;
        s.clumpBegin[c] = r.first;
        s.clumpEnd[c] = r.last + 1;
        form.clumpTemplate.push_back(kRelease);
        ++form.rigid;
    }
    s.prepared = false;
    core::clearLedger(s);
    return form;
}

core::State clumpsBackToClusters(const core::State& rigid, const RigidForm& form) {
    return clumpsToClusters(rigid, {}, form.clumpTemplate, 0.0, core::BondStrength{});
}

RelaxOutcome relaxBed(const core::State& start, bool rigidParticles, double safety, double ratio, double maxTime,
                      const PhaseControl& control, double stepFactor, bool waitForKineticDecay) {
    PhaseChain chain(StageCheckpoints{}, control);
    return relaxBed([&start] { return start; }, rigidParticles, safety, ratio, maxTime, stepFactor, waitForKineticDecay, chain);
}

RelaxOutcome relaxBed(const std::function<core::State()>& start, bool rigidParticles, double safety, double ratio,
                      double maxTime, double stepFactor, bool waitForKineticDecay, PhaseChain& chain,
                      const BodyAtRest& atRest) {
    Log& log = Log::instance();
    auto readyOf = [&atRest](const core::Simulation& sim) -> PhaseCondition {
        if (!atRest) return {};
        return {[&atRest, &sim] { return atRest.speed(sim) < atRest.limit; },
                [&atRest, &sim] {
                    char text[120];
                    std::snprintf(text, sizeof text, "%s %.3g m/s (at rest below %.3g)", atRest.name.c_str(), atRest.speed(sim),
                                  atRest.limit);
                    return std::string(text);
                }};
    };
    // the body's own test judges its motion; the bed's creep is the rest's
    chain.setCreepExcept(atRest ? atRest.clump : -1, atRest.name);
    auto& values = chain.values();
    const std::size_t first = chain.begun();
    core::State state = chain.resuming() ? chain.state() : core::State{};
    const std::string& source = chain.resumeSource();
    auto breaksOf = [](const core::Simulation& sim) { return static_cast<double>(sim.bondBreaks().size()); };

    // the main phase, density-scaled when asked; the ledger is off while the masses are not the real ones
    if (const auto begun = chain.begin("relax", "relax.maxTime"); begun != PhaseChain::Start::Done) {
        if (begun == PhaseChain::Start::Fresh) {
            state = start();
            std::vector<double>& form = values["relax.rigidForm"];
            form.clear();
            if (rigidParticles) {
                RigidForm rigid = clustersToClumps(state);
                log.line("relax: " + std::to_string(rigid.rigid) + " particles relax as rigid bodies");
                form.assign(rigid.clumpTemplate.begin(), rigid.clumpTemplate.end());
                state = std::move(rigid.state);
            }
            values["relax.tracked"] = {state.settings.trackEnergy ? 1.0 : 0.0};
            if (stepFactor > 1.0) state.settings.trackEnergy = false;
        }
        core::Simulation sim;
        sim.loadState(state);
        if (begun == PhaseChain::Start::Fresh) {
            if (stepFactor > 1.0) {
                const double most = sim.scaleInertiaForStep(stepFactor);
                log.line("relax: density scaling for a step up to " + formatNumber(stepFactor) +
                         " times longer; the lightest bodies are up to " + formatNumber(most) + " times heavier");
            }
            sim.setAutomaticTimeStep(safety);
            values["relax.breaksBefore"] = {breaksOf(sim)};
        }
        const PhaseReport relaxed = chain.run(sim, ratio, maxTime, {}, readyOf(sim), waitForKineticDecay, !(stepFactor > 1.0));
        if (!relaxed.converged) {
            // At its time limit the relaxation has failed whatever the bonded phase would do (the outcome
            // needs both at rest), so it ends here, not after hours of that phase, and the phase is not
            // recorded as done: its last checkpoint is where a resume with a raised limit goes on.
            RelaxOutcome failed;
            failed.phases.assign(chain.reports().begin() + static_cast<std::ptrdiff_t>(first), chain.reports().end());
            failed.bondsBroken = static_cast<std::size_t>(breaksOf(sim) - valueOf(values, "relax.breaksBefore", source));
            for (const PhaseReport& p : failed.phases) failed.simulatedTime += p.simulatedTime;
            failed.finalRatio = relaxed.finalRatio;
            failed.state = sim.saveState();
            return failed;
        }
        values["relax.broken"] = {breaksOf(sim) - valueOf(values, "relax.breaksBefore", source)};
        sim.removeInertiaScaling();
        state = sim.saveState();
        state.settings.trackEnergy = valueOf(values, "relax.tracked", source) != 0;
        state.energyStarted = false;
        chain.end(state);
    }
    // from a rigid equilibrium only the bonds take up their share: the motion is already down; after a
    // bonded relaxation this phase only confirms the ratio at the real masses
    if (const auto begun = chain.begin("bonds", "relax.maxTime"); begun != PhaseChain::Start::Done) {
        if (begun == PhaseChain::Start::Fresh && rigidParticles) {
            RigidForm form;
            for (double t : values["relax.rigidForm"]) form.clumpTemplate.push_back(static_cast<int>(t));
            state = clumpsBackToClusters(state, form);
        }
        core::Simulation sim;
        sim.loadState(state);
        if (begun == PhaseChain::Start::Fresh) {
            sim.setAutomaticTimeStep(safety);
            values["bonds.breaksBefore"] = {breaksOf(sim)};
        }
        const bool settled = chain.run(sim, ratio, maxTime, {}, readyOf(sim), false).converged;
        values["bonds.broken"] = {breaksOf(sim) - valueOf(values, "bonds.breaksBefore", source)};
        state = sim.saveState();
        if (settled) chain.end(state); // else, as above: a resume with a raised limit goes on within it
    }
    RelaxOutcome out;
    out.phases.assign(chain.reports().begin() + static_cast<std::ptrdiff_t>(first), chain.reports().end());
    out.bondsBroken = static_cast<std::size_t>(valueOf(values, "relax.broken", source) + valueOf(values, "bonds.broken", source));
    out.converged = true;
    for (const PhaseReport& p : out.phases) {
        out.converged = out.converged && p.converged;
        out.simulatedTime += p.simulatedTime;
    }
    out.finalRatio = out.phases.back().finalRatio;
    out.state = state;
    return out;
}

} // namespace bdem::ballast
