#include "bdem/ballast/LoadTests.h"

#include "PackingSteps.h"
#include "bdem/ballast/SleeperPlacement.h"

#include "bdem/base/Error.h"
#include "bdem/base/Log.h"
#include "bdem/base/Progress.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <map>
#include <numbers>
#include <optional>
#include <sstream>

namespace bdem::ballast {

// ---- the fastener load ---------------------------------------------------------------------------------

FastenerLoad FastenerLoad::sine(double amplitude, double frequency) {
    FastenerLoad l;
    l.amplitude_ = amplitude;
    l.frequency_ = frequency;
    return l;
}

FastenerLoad FastenerLoad::table(std::vector<double> times, std::vector<double> forces) {
    FastenerLoad l;
    l.times_ = std::move(times);
    l.forces_ = std::move(forces);
    return l;
}

double FastenerLoad::operator()(double t) const {
    if (times_.empty())
        return amplitude_ * (-1.0 - std::sin(2 * std::numbers::pi * frequency_ * t - 0.5 * std::numbers::pi));
    if (t <= times_.front()) return forces_.front();
    if (t >= times_.back()) return forces_.back();
    const std::size_t k = static_cast<std::size_t>(std::upper_bound(times_.begin(), times_.end(), t) - times_.begin());
    const double w = (t - times_[k - 1]) / (times_[k] - times_[k - 1]);
    return (1 - w) * forces_[k - 1] + w * forces_[k];
}

FastenerLoad readLoadTable(const std::string& text, const std::string& where) {
    std::istringstream in(text);
    std::string line;
    std::vector<double> times, forces;
    int row = 0;
    bool header = true;
    while (std::getline(in, line)) {
        ++row;
        if (line.find_first_not_of(" \t\r") == std::string::npos || line[line.find_first_not_of(" \t")] == '#') continue;
        for (char& ch : line)
            if (ch == ',' || ch == ';' || ch == '\t') ch = ' ';
        std::istringstream fields(line);
        double t = 0, f = 0;
        std::string rest;
        const bool numbers = static_cast<bool>(fields >> t >> f) && !(fields >> rest);
        if (!numbers) {
            if (header) {
                header = false;
                continue; // the first non-numeric line names the columns
            }
            throw InputError(where + ": row " + std::to_string(row) + " '" + line +
                             "' is not two numbers 'time [s], force per fastener [N]'");
        }
        header = false;
        if (!std::isfinite(t) || !std::isfinite(f))
            throw InputError(where + ": row " + std::to_string(row) + " holds a value that is not finite");
        if (t < 0) throw InputError(where + ": row " + std::to_string(row) + ": time " + std::to_string(t) + " s is negative");
        if (!times.empty() && !(t > times.back()))
            throw InputError(where + ": row " + std::to_string(row) + ": time " + std::to_string(t) +
                             " s is not after the previous row's " + std::to_string(times.back()) +
                             " s; times must increase strictly");
        times.push_back(t);
        forces.push_back(f);
    }
    if (times.size() < 2) throw InputError(where + ": needs at least two rows 'time [s], force per fastener [N]'");
    return FastenerLoad::table(std::move(times), std::move(forces));
}

// ---- tables ---------------------------------------------------------------------------------------------

const std::vector<NamedColumn>& cyclicSampleColumns() {
    static const std::vector<NamedColumn> c = {
        {"time", "s"}, {"cycle", "-"}, {"load per fastener", "N"}, {"total load", "N"},
        {"sleeper vertical displacement", "m"}, {"sleeper rotation x", "rad"}, {"sleeper rotation y", "rad"},
        {"sleeper rotation z", "rad"}, {"ballast contacts", "-"}, {"mean contact force", "N"},
        {"max contact force", "N"}, {"min contact force", "N"}, {"broken in tension", "-"}, {"broken in shear", "-"},
        {"kinetic energy", "J"}, {"strain energy", "J"}, {"friction dissipated", "J"}, {"damping dissipated", "J"},
        {"boundary work", "J"}, {"bond break released", "J"}, {"energy residual", "J"}, {"time step", "s"},
        {"walls vertical reaction", "N"}};
    return c;
}

const std::vector<NamedColumn>& cyclicCycleColumns() {
    static const std::vector<NamedColumn> c = {
        {"cycle", "-"}, {"time", "s"}, {"settlement", "m"}, {"peak displacement in cycle", "m"},
        {"max mean contact force in cycle", "N"}, {"min mean contact force in cycle", "N"},
        {"broken in tension", "-"}, {"broken in shear", "-"}, {"broken total", "-"}};
    return c;
}

const std::vector<NamedColumn>& cyclicMonitorColumns() {
    static const std::vector<NamedColumn> c = {{"time", "s"},          {"monitor", "-"},        {"cluster", "-"},
                                               {"velocity x", "m/s"},  {"velocity y", "m/s"},   {"velocity z", "m/s"},
                                               {"acceleration x", "m/s^2"}, {"acceleration y", "m/s^2"},
                                               {"acceleration z", "m/s^2"}};
    return c;
}

namespace {

/// A held translation keeps the velocity the clump has (that is how a prescribed motion is set), so a
/// restraint that means "does not move this way" must also take that velocity away. Before it did, the
/// rails kept what the placement's relaxation had left: on the quick bed of seed 1 the sleeper came in
/// at 1.2 cm/s along itself and 1.8 cm/s along the track, was driven through the cribs at that speed
/// for the whole run, rose 5 mm in the no-load baseline and fed the bed a tenth of the load's work.
/// `label` non-empty: say in the log how fast the sleeper came in (at the start of a run, not at each
/// checkpoint, where the held directions are still).
void holdStill(core::Simulation& sim, int clump, unsigned dofs, const std::string& label) {
    core::Vec3 v = sim.clumpVelocity(clump);
    const core::Vec3 w = sim.clumpAngularVelocity(clump);
    if (!label.empty()) {
        char text[240];
        std::snprintf(text, sizeof text,
                      "%s: the sleeper starts at %.3g m/s and %.3g rad/s (what its relaxation left); the "
                      "directions the restraint holds are stopped",
                      label.c_str(), v.norm(), w.norm());
        Log::instance().line(text);
    }
    for (int k = 0; k < 3; ++k)
        if (dofs & (1u << k)) v[k] = 0;
    sim.setClumpVelocity(clump, v, w);
}

enum SampleColumn { kTime = 0, kCycle, kLoad, kTotalLoad, kDisplacement, kMeanForce = 9, kTension = 12, kShear = 13 };

std::vector<double> flattenRows(const std::vector<std::vector<double>>& rows) {
    std::vector<double> out;
    for (const auto& r : rows) out.insert(out.end(), r.begin(), r.end());
    return out;
}

std::vector<std::vector<double>> unflattenRows(const std::vector<double>& flat, std::size_t width, const std::string& where,
                                               const std::string& name) {
    if (flat.size() % width != 0)
        throw InputError(where + ": the checkpoint table '" + name + "' does not hold whole rows; the checkpoint is damaged");
    std::vector<std::vector<double>> rows;
    for (std::size_t k = 0; k < flat.size(); k += width) rows.emplace_back(flat.begin() + k, flat.begin() + k + width);
    return rows;
}

/// `writer`: the tool whose stage or checkpoint holds the numbers, for the message.
const std::vector<double>& required(const std::map<std::string, std::vector<double>>& numbers, const std::string& key,
                                    const std::string& where, const char* writer = "runCyclic") {
    const auto it = numbers.find(key);
    if (it == numbers.end())
        throw InputError(where + ": '" + key + "' is missing; the stage was not written by " + writer);
    return it->second;
}

} // namespace

bool CyclicRecord::present(const std::map<std::string, std::vector<double>>& numbers) {
    return numbers.count("cyclicStart") > 0;
}

void CyclicRecord::store(std::map<std::string, std::vector<double>>& numbers) const {
    const auto& q = startOrientation;
    numbers["cyclicStart"] = {startTime, startCentroid.x(), startCentroid.y(), startCentroid.z(), q.w(), q.x(), q.y(),
                              q.z(), startTension, startShear, static_cast<double>(cyclesDone)};
    numbers["cyclicMonitorGroups"] = std::vector<double>(monitorGroups.begin(), monitorGroups.end());
    numbers["cyclicSamples"] = flattenRows(samples);
    numbers["cyclicCycles"] = flattenRows(cycles);
    numbers["cyclicMonitors"] = flattenRows(monitors);
    if (!rigidForm.empty()) numbers["cyclicRigidForm"] = std::vector<double>(rigidForm.begin(), rigidForm.end());
}

CyclicRecord CyclicRecord::load(const std::map<std::string, std::vector<double>>& numbers, const std::string& where) {
    CyclicRecord r;
    const auto& s = required(numbers, "cyclicStart", where);
    if (s.size() != 11) throw InputError(where + ": 'cyclicStart' has " + std::to_string(s.size()) + " values, not 11");
    r.startTime = s[0];
    r.startCentroid = Vec3(s[1], s[2], s[3]);
    r.startOrientation = core::Quat(s[4], s[5], s[6], s[7]);
    r.startTension = s[8];
    r.startShear = s[9];
    r.cyclesDone = static_cast<int>(s[10]);
    for (double g : required(numbers, "cyclicMonitorGroups", where)) r.monitorGroups.push_back(static_cast<int>(g));
    r.samples = unflattenRows(required(numbers, "cyclicSamples", where), cyclicSampleColumns().size(), where, "samples");
    r.cycles = unflattenRows(required(numbers, "cyclicCycles", where), cyclicCycleColumns().size(), where, "cycles");
    r.monitors = unflattenRows(required(numbers, "cyclicMonitors", where), cyclicMonitorColumns().size(), where, "monitors");
    if (const auto form = numbers.find("cyclicRigidForm"); form != numbers.end())
        for (double t : form->second) r.rigidForm.push_back(static_cast<int>(t));
    if (r.cycles.size() != static_cast<std::size_t>(r.cyclesDone))
        throw InputError(where + ": the checkpoint holds " + std::to_string(r.cycles.size()) + " cycle rows for " +
                         std::to_string(r.cyclesDone) + " cycles done; it is damaged");
    return r;
}

// ---- measurements ---------------------------------------------------------------------------------------

BallastForceStatistics ballastContactForces(const core::Simulation& sim, int sleeperClump) {
    BallastForceStatistics s;
    double sum = 0;
    s.min = std::numeric_limits<double>::infinity();
    for (const auto& [i, j] : sim.candidatePairs()) {
        if (sim.sphereClump(i) == sleeperClump || sim.sphereClump(j) == sleeperClump) continue;
        if (sim.sphereGroup(i) == sim.sphereGroup(j) && sim.sphereGroup(i) >= 0) continue; // inside one particle
        const double f = sim.pairForce(i, j).norm();
        if (f == 0) continue;
        ++s.contacts;
        sum += f;
        s.max = std::max(s.max, f);
        s.min = std::min(s.min, f);
    }
    // a mirrored model's contacts with images of ballast spheres are contacts of the full scene's bed
    // (an image of a sphere of one's own particle is another particle); one with its own image is half
    double weight = static_cast<double>(s.contacts);
    for (const core::Simulation::ImageContact& c : sim.imageContacts()) {
        if (sim.sphereClump(c.i) == sleeperClump || sim.sphereClump(c.j) == sleeperClump) continue;
        const double f = c.force.norm();
        const double share = c.i == c.j ? 0.5 : 1.0;
        ++s.contacts;
        weight += share;
        sum += share * f;
        s.max = std::max(s.max, f);
        s.min = std::min(s.min, f);
    }
    if (s.contacts == 0) s.min = 0;
    else s.mean = sum / weight;
    return s;
}

std::vector<int> nearestClusters(const core::State& state, int sleeperClump, const std::vector<Vec3>& points,
                                 const std::string& where) {
    if (points.empty()) return {};
    std::map<int, std::pair<Vec3, double>> centres; // group -> (mass moment, mass)
    for (std::size_t s = 0; s < state.radius.size(); ++s) {
        if (state.group[s] < 0 || (sleeperClump >= 0 && state.clump[s] == sleeperClump)) continue;
        const double m = std::pow(state.radius[s], 3); // one density: volume weights as mass
        // Eigen vectors are not zeroed by default construction, so the entry starts explicitly at zero
        auto& c = centres.try_emplace(state.group[s], Vec3::Zero(), 0.0).first->second;
        c.first += m * state.position[s];
        c.second += m;
    }
    if (centres.empty()) throw InputError(where + ": the stage holds no ballast particle to monitor");
    std::vector<int> out;
    for (Vec3 p : points) {
        // in a mirrored model, a point beyond a plane is watched on its mirror particle
        for (int bit = 0; bit < 6; ++bit) {
            if (!(state.settings.mirrorPlanes & (1 << bit))) continue;
            const int axis = bit % 3;
            const double plane = state.settings.mirrorPlane(bit);
            if (bit < 3 ? p[axis] < plane : p[axis] > plane) p[axis] = 2.0 * plane - p[axis];
        }
        int best = -1;
        double bestDistance = std::numeric_limits<double>::infinity();
        for (const auto& [group, c] : centres) {
            const double d = state.settings.nearestImage(c.first / c.second - p).squaredNorm();
            if (d < bestDistance) {
                bestDistance = d;
                best = group;
            }
        }
        out.push_back(best);
    }
    return out;
}

// ---- the cyclic run ---------------------------------------------------------------------------------------

namespace {

class CyclicRun {
public:
    CyclicRun(const SleeperRecord& sleeper, const CyclicSettings& settings, CyclicRecord& record)
        : sleeper_(sleeper), settings_(settings), record_(record) {}

    core::State run(const core::State& input, CyclicOutput& output) {
        const bool fresh = record_.cyclesDone == 0;
        core::State start = input;
        if (fresh) {
            record_.rigidForm.clear();
            if (settings_.breakable) start = outsideTheZoneRigid(input);
        }
        sim_.loadState(start);
        if (fresh) begin(start);
        prepare();
        if (fresh) {
            sim_.rebaselineEnergy();
            output.snapshot(0, sim_);
        }
        findMonitorSpheres(input);
        const double period = 1.0 / settings_.frequency;
        Progress progress(settings_.progressLabel, settings_.cycles, settings_.progressInterval,
                          (sim_.time() - record_.startTime) / period);
        for (int c = record_.cyclesDone + 1; c <= settings_.cycles; ++c) {
            const std::size_t firstSample = record_.samples.size();
            for (int s = 1; s <= settings_.samplesPerCycle; ++s) {
                const double target = record_.startTime + ((c - 1) + double(s) / settings_.samplesPerCycle) * period;
                advanceTo(target);
                sample();
                progress.update((sim_.time() - record_.startTime) / period, details(), false);
            }
            closeCycle(c, firstSample);
            record_.cyclesDone = c;
            const bool last = c == settings_.cycles;
            if (last || (settings_.snapshotEvery > 0 && c % settings_.snapshotEvery == 0)) output.snapshot(c, sim_);
            if (!last && settings_.checkpointEvery > 0 && c % settings_.checkpointEvery == 0) {
                // Both the uninterrupted run and a resumed one go on from the saved state, set up the same
                // way, so they cannot differ by anything the state does not hold.
                const core::State saved = sim_.saveState();
                output.checkpoint(c, saved, record_);
                sim_.loadState(saved);
                prepare();
            }
        }
        progress.update(settings_.cycles, details(), true);
        if (record_.rigidForm.empty()) return sim_.saveState();
        RigidForm form;
        form.clumpTemplate = record_.rigidForm;
        return clumpsBackToClusters(sim_.saveState(), form);
    }

private:
    core::State outsideTheZoneRigid(const core::State& input) {
        RigidForm form = clustersToClumps(input, settings_.breakable);
        std::size_t clusters = 0;
        {
            std::vector<int> groups;
            for (std::size_t k = 0; k < input.radius.size(); ++k)
                if (input.clump[k] < 0 && input.group[k] >= 0) groups.push_back(input.group[k]);
            std::sort(groups.begin(), groups.end());
            clusters = static_cast<std::size_t>(std::unique(groups.begin(), groups.end()) - groups.begin());
        }
        Log::instance().line(settings_.progressLabel.substr(0, settings_.progressLabel.find(',')) + ": " +
                             std::to_string(clusters - form.rigid) + " of " + std::to_string(clusters) +
                             " particles breakable in the breakage zone, " + std::to_string(form.rigid) +
                             " rigid outside it");
        if (clusters > 0 && form.rigid == clusters)
            throw InputError("the breakage zone holds no ballast particle: it lies outside the bed");
        record_.rigidForm = form.clumpTemplate;
        return std::move(form.state);
    }

    void begin(const core::State& input) {
        record_.startTime = input.time;
        record_.startCentroid = input.clumpPosition[sleeper_.clump];
        record_.startOrientation = input.clumpOrientation[sleeper_.clump];
        record_.startTension = static_cast<double>(sim_.brokenInTension());
        record_.startShear = static_cast<double>(sim_.brokenInShear());
        record_.monitorGroups = nearestClusters(input, sleeper_.clump, settings_.monitors, "runCyclic monitors");
        record_.samples.clear();
        record_.cycles.clear();
        record_.monitors.clear();
    }

    void prepare() {
        core::Settings e = sim_.settings();
        e.localDamping = settings_.damping;
        e.threads = settings_.threads;
        e.trackEnergy = true;
        sim_.setSettings(e);
        holdStill(sim_, sleeper_.clump, settings_.sleeperDofs,
                  record_.cyclesDone == 0 ? settings_.progressLabel.substr(0, settings_.progressLabel.find(','))
                                          : std::string());
        sim_.setClumpDofs(sleeper_.clump, settings_.sleeperDofs); // stops the held rotations
        sim_.setAutomaticTimeStep(settings_.timeStepSafety);
        // fastener arms in the body frame of the clump as built, and the share of each fastener's load that
        // the model's part of the sleeper carries: a fastener on a mirror plane that cuts the sleeper (a
        // rail seat at its mid-plane, with mirror ends) is shared with its image, half on each side
        std::vector<Vec3> arms;
        std::vector<double> shares;
        fastenerShareSum_ = 0;
        const unsigned cut = sim_.clumpMirrorCut(sleeper_.clump);
        for (const Vec3& p : sleeper_.fasteners) {
            arms.push_back(sleeper_.orientationAtCreation.conjugate() * (p - sleeper_.centroidAtCreation));
            double share = 1.0;
            for (int bit = 0; bit < 6; ++bit) {
                const double plane = sim_.settings().mirrorPlane(bit);
                if ((cut & (1u << bit)) && std::abs(p[bit % 3] - plane) <= 1e-9 * std::max(1.0, std::abs(plane))) share *= 0.5;
            }
            shares.push_back(share);
            fastenerShareSum_ += share;
        }
        const FastenerLoad load = settings_.load;
        const double start = record_.startTime;
        sim_.setClumpLoad(sleeper_.clump, [arms, shares, load, start](double t, const Vec3&, const core::Quat& q,
                                                                      Vec3& force, Vec3& torque) {
            const double perFastener = load(t - start);
            force.setZero();
            torque.setZero();
            for (std::size_t k = 0; k < arms.size(); ++k) {
                const Vec3 each(0, 0, shares[k] * perFastener);
                force += each;
                torque += (q * arms[k]).cross(each);
            }
        });
    }

    void findMonitorSpheres(const core::State& state) {
        monitorSpheres_.assign(record_.monitorGroups.size(), {});
        for (std::size_t s = 0; s < state.radius.size(); ++s)
            for (std::size_t m = 0; m < record_.monitorGroups.size(); ++m)
                if (state.group[s] == record_.monitorGroups[m] && state.clump[s] != sleeper_.clump)
                    monitorSpheres_[m].push_back(static_cast<int>(s));
    }

    Vec3 monitorVelocity(std::size_t m) const {
        Vec3 momentum = Vec3::Zero();
        double mass = 0;
        for (int s : monitorSpheres_[m]) {
            momentum += sim_.sphereMass(s) * sim_.velocities()[s];
            mass += sim_.sphereMass(s);
        }
        return mass > 0 ? Vec3(momentum / mass) : Vec3::Zero();
    }

    /// Step until the time reaches `target`; the last step on its own, so the monitors' acceleration is
    /// that step's velocity change.
    void advanceTo(double target) {
        for (;;) {
            const double dt = sim_.timeStep();
            const double left = target - sim_.time();
            const double n = dt > 0 ? std::ceil(left / dt - 1e-9) : 1.0;
            if (n <= 1) break;
            sim_.step(static_cast<std::int64_t>(std::min(n - 1, 1e6)));
        }
        std::vector<Vec3> before;
        for (std::size_t m = 0; m < monitorSpheres_.size(); ++m) before.push_back(monitorVelocity(m));
        const double dt = sim_.timeStep();
        sim_.step(1);
        for (std::size_t m = 0; m < monitorSpheres_.size(); ++m) {
            const Vec3 v = monitorVelocity(m), a = (v - before[m]) / dt;
            record_.monitors.push_back({sim_.time(), double(m + 1), double(record_.monitorGroups[m]), v.x(), v.y(), v.z(),
                                        a.x(), a.y(), a.z()});
        }
    }

    void sample() {
        const double t = sim_.time();
        const double perFastener = settings_.load(t - record_.startTime);
        double reaction = 0;
        for (const core::Wall& w : sim_.walls()) reaction += w.force.z();
        const Vec3 c = sim_.clumpPosition(sleeper_.clump);
        const Eigen::AngleAxisd turn(sim_.clumpOrientation(sleeper_.clump) * record_.startOrientation.conjugate());
        const Vec3 rotation = turn.angle() * turn.axis();
        const BallastForceStatistics forces = ballastContactForces(sim_, sleeper_.clump);
        const core::EnergyLedger e = sim_.energy();
        record_.samples.push_back({t, (t - record_.startTime) * settings_.frequency, perFastener, fastenerShareSum_ * perFastener,
                                   c.z() - record_.startCentroid.z(), rotation.x(), rotation.y(), rotation.z(),
                                   double(forces.contacts), forces.mean, forces.max, forces.min,
                                   double(sim_.brokenInTension()) - record_.startTension,
                                   double(sim_.brokenInShear()) - record_.startShear, e.kinetic,
                                   e.contactStrain + e.bondStrain, e.frictionDissipated, e.dampingDissipated,
                                   e.boundaryWork, e.bondBreakReleased, e.residual(), sim_.timeStep(), reaction});
    }

    void closeCycle(int cycle, std::size_t firstSample) {
        double peak = 0, maxMean = 0, minMean = std::numeric_limits<double>::infinity();
        for (std::size_t k = firstSample; k < record_.samples.size(); ++k) {
            const auto& s = record_.samples[k];
            peak = std::max(peak, -s[kDisplacement]);
            maxMean = std::max(maxMean, s[kMeanForce]);
            minMean = std::min(minMean, s[kMeanForce]);
        }
        const auto& last = record_.samples.back();
        record_.cycles.push_back({double(cycle), last[kTime], -last[kDisplacement], peak, maxMean, minMean, last[kTension],
                                  last[kShear], last[kTension] + last[kShear]});
    }

    std::string details() const {
        char text[240];
        const auto& s = record_.samples.empty() ? std::vector<double>(cyclicSampleColumns().size(), 0.0) : record_.samples.back();
        std::snprintf(text, sizeof text, "cycle %.2f  t = %.4g s  settlement = %.4g mm  broken %g tension, %g shear  dt = %.3g s",
                      s[kCycle], sim_.time(), -1e3 * s[kDisplacement], s[kTension], s[kShear], sim_.timeStep());
        return text;
    }

    const SleeperRecord& sleeper_;
    double fastenerShareSum_ = 0; ///< the fasteners the model carries, a shared one counting by its share
    const CyclicSettings& settings_;
    CyclicRecord& record_;
    core::Simulation sim_;
    std::vector<std::vector<int>> monitorSpheres_;
};

} // namespace

core::State runCyclic(const core::State& state, const SleeperRecord& sleeper, const CyclicSettings& settings,
                      CyclicRecord& record, CyclicOutput& output) {
    requireSet(settings.damping, "CyclicSettings.damping");
    CyclicRun run(sleeper, settings, record);
    return run.run(state, output);
}

// ---- the lateral push ---------------------------------------------------------------------------------------

namespace {

constexpr std::size_t kLateralColumns = 7;

void setUpPush(core::Simulation& sim, const SleeperRecord& sleeper, const LateralSettings& settings) {
    core::Settings e = sim.settings();
    e.localDamping = settings.damping;
    e.threads = settings.threads;
    sim.setSettings(e);
    const int c = sleeper.clump;
    sim.setClumpDofs(c, core::FixX | core::FixY | core::FixRotation | (settings.verticalFree ? 0u : core::FixZ));
    sim.setClumpVelocity(c, Vec3(settings.rate, 0, 0), Vec3::Zero());
    sim.setAutomaticTimeStep(settings.timeStepSafety);
}

} // namespace

void LateralRecord::store(std::map<std::string, std::vector<double>>& numbers) const {
    numbers["lateralStart"] = {startTime, startCentroid.x(), startCentroid.y(), startCentroid.z(), static_cast<double>(firstStep)};
    std::vector<double>& flat = numbers["lateralSamples"];
    flat.clear();
    for (const LateralSample& s : samples)
        flat.insert(flat.end(), {s.displacement, s.verticalDisplacement, s.total, s.base, s.crib, s.shoulder, s.top});
}

LateralRecord LateralRecord::load(const std::map<std::string, std::vector<double>>& numbers, const std::string& where) {
    const std::vector<double>& start = required(numbers, "lateralStart", where, "pushLateral");
    if (start.size() != 5) throw InputError(where + ": 'lateralStart' has " + std::to_string(start.size()) + " values, not 5");
    LateralRecord r;
    r.startTime = start[0];
    r.startCentroid = Vec3(start[1], start[2], start[3]);
    r.firstStep = static_cast<std::int64_t>(start[4]);
    const std::vector<double>& flat = required(numbers, "lateralSamples", where, "pushLateral");
    if (flat.size() % kLateralColumns != 0)
        throw InputError(where + ": the checkpoint table 'lateralSamples' does not hold whole rows; the checkpoint is damaged");
    for (std::size_t k = 0; k < flat.size(); k += kLateralColumns) {
        LateralSample s;
        s.displacement = flat[k];
        s.verticalDisplacement = flat[k + 1];
        s.total = flat[k + 2];
        s.base = flat[k + 3];
        s.crib = flat[k + 4];
        s.shoulder = flat[k + 5];
        s.top = flat[k + 6];
        r.samples.push_back(s);
    }
    return r;
}

LateralResult pushLateral(const core::State& state, const SleeperRecord& sleeper, const LateralSettings& settings) {
    LateralRecord record;
    return pushLateral(state, sleeper, settings, record);
}

LateralResult pushLateral(const core::State& state, const SleeperRecord& sleeper, const LateralSettings& settings,
                          LateralRecord& record, LateralOutput* output, const core::State* resumeFrom) {
    // existing clumps keep their indices in the rigid form, so the sleeper record stays valid; a resumed
    // push forms it again from the same input, for the way back to clusters at the end
    std::optional<RigidForm> rigid;
    if (settings.rigidParticles) {
        rigid = clustersToClumps(state);
        Log::instance().line("push: " + std::to_string(rigid->rigid) + " ballast particles pushed as rigid bodies");
    }
    const int c = sleeper.clump;
    core::Simulation sim;
    if (resumeFrom) {
        sim.loadState(*resumeFrom);
        setUpPush(sim, sleeper, settings);
    } else {
        sim.loadState(rigid ? rigid->state : state);
        setUpPush(sim, sleeper, settings);
        sim.rebaselineEnergy(); // the balance of this push alone, not of the stages before it
        record = LateralRecord{};
        record.startCentroid = sim.clumpPosition(c);
        record.startTime = sim.time();
        record.firstStep = sim.stepCount();
    }
    LateralResult result;
    Progress progress("push [um]", settings.finalDisplacement * 1e6, settings.progressInterval,
                      record.samples.empty() ? 0.0 : 1e6 * record.samples.back().displacement);
    for (int k = static_cast<int>(record.samples.size()) + 1; k <= settings.samples; ++k) {
        const double target = record.startTime + settings.finalDisplacement * k / settings.samples / settings.rate;
        for (;;) {
            const double dt = sim.timeStep();
            const double n = dt > 0 ? std::ceil((target - sim.time()) / dt - 1e-9) : 1.0;
            if (n < 1) break;
            sim.step(static_cast<std::int64_t>(std::min(n, 1e6)));
        }
        LateralSample s;
        const Vec3 now = sim.clumpPosition(c);
        s.displacement = now.x() - record.startCentroid.x();
        s.verticalDisplacement = now.z() - record.startCentroid.z();
        // a sleeper the mirror ends still cut (a push of the half bay) is part of the whole: its images too
        s.total = -sim.clumpForce(c).x();
        const std::vector<unsigned> parts = core::mirrorSubsets(sim.clumpMirrorCut(c));
        for (auto part = parts.begin() + 1; part != parts.end(); ++part)
            s.total -= core::MirrorImage(sim.settings(), *part).vector(sim.clumpForce(c)).x();
        for (const SleeperContact& contact : sleeperContacts(sim, sleeper)) {
            const double resist = -contact.force.x();
            switch (contact.face) {
            case SleeperFace::Base: s.base += resist; break;
            case SleeperFace::Crib: s.crib += resist; break;
            case SleeperFace::Shoulder: s.shoulder += resist; break;
            case SleeperFace::Top: s.top += resist; break;
            }
        }
        record.samples.push_back(s);
        char text[200];
        std::snprintf(text, sizeof text, "displacement = %.3f mm  resistance = %.4g N (base %.3g, crib %.3g, shoulder %.3g)",
                      1e3 * s.displacement, s.total, s.base, s.crib, s.shoulder);
        progress.update(1e6 * s.displacement, text, k == settings.samples);
        if (k < settings.samples && settings.checkpointEvery > 0 && k % settings.checkpointEvery == 0) {
            // the uninterrupted push and a resumed one go on from the saved state, set up the same way,
            // so they cannot differ by anything the state does not hold (with or without an output)
            const core::State saved = sim.saveState();
            if (output) output->checkpoint(k, saved, record);
            sim.loadState(saved);
            setUpPush(sim, sleeper, settings);
        }
    }
    result.samples = record.samples;
    LateralSample& mean = result.atReport;
    for (const LateralSample& s : result.samples) {
        if (std::abs(s.displacement - settings.reportAt) > 0.5 * settings.reportWindow) continue;
        ++result.samplesInWindow;
        mean.displacement += s.displacement;
        mean.verticalDisplacement += s.verticalDisplacement;
        mean.total += s.total;
        mean.base += s.base;
        mean.crib += s.crib;
        mean.shoulder += s.shoulder;
        mean.top += s.top;
    }
    if (result.samplesInWindow == 0)
        throw InputError("pushLateral: no sample lies within report.window of report.displacement; make the window wider "
                         "or sample more often (push.samples)");
    const double n = static_cast<double>(result.samplesInWindow);
    for (double* v : {&mean.displacement, &mean.verticalDisplacement, &mean.total, &mean.base, &mean.crib, &mean.shoulder, &mean.top})
        *v /= n;
    result.steps = sim.stepCount() - record.firstStep;
    result.state = rigid ? clumpsBackToClusters(sim.saveState(), *rigid) : sim.saveState();
    return result;
}

} // namespace bdem::ballast
