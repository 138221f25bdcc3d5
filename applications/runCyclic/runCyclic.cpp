// runCyclic: the cyclic fastener load on the sleeper (F(t) = F0 (-1 - sin(2 pi f t - pi/2)) or a table),
// with settlement, contact forces, breakage, energy and monitor particles recorded; snapshots as a .pvd
// series; checkpoints that -resume continues from, bit for bit.
#include "CaseDictionaries.h"
#include "CheckpointFolder.h"
#include "CyclicReports.h"
#include "StageReports.h"

#include "bdem/ballast/LoadTests.h"
#include "bdem/base/Error.h"
#include "bdem/base/Log.h"
#include "bdem/caseio/StateFile.h"
#include "bdem/tool/Tool.h"

#include <cstdio>
#include <fstream>
#include <iterator>
#include <sstream>

using namespace bdem;
namespace fs = std::filesystem;

namespace {

const config::Schema& runCyclicDict() {
    static const config::Schema schema = [] {
        using namespace config;
        // every default is the library's own, so the two cannot drift apart
        const ballast::CyclicSettings defaults{};
        Schema s("system/runCyclicDict", "cyclic fastener load on the sleeper");
        s.real("load.amplitude", defaults.load.amplitude(), positive(), "F0 of F(t) = F0 (-1 - sin(2 pi f t - pi/2)): the load peaks at 2 F0 [N]")
            .choice("load.amplitudePer", "fastener", {"fastener", "sleeper"},
                    "F0 acts at each of the four fasteners (the reference study read literally) or on the whole "
                    "sleeper (a quarter at each fastener)")
            .real("load.frequency", defaults.frequency, openRange(0, 1e4), "loading frequency; also the cycle length with a table [Hz]")
            .integer("load.cycles", defaults.cycles, closed(1, 1e6), "number of load cycles [-]")
            .choice("load.spectrum", "formula", {"formula", "table"},
                    "formula: F(t) above; table: force per fastener from constant/load.csv (time [s], force [N], "
                    "downward negative), held at its last value")
            .choice("sleeper.restraint", "rails", {"rails", "free"},
                    "rails: the sleeper moves as the rails fastened to it let it: it sinks and tilts about the "
                    "track axis, but neither moves along or across the track nor turns about its own long axis or "
                    "the vertical; free: all six degrees of freedom, as a loose block (a sleeper narrower than it "
                    "is tall rolls over)")
            .real("run.damping", 0.157, halfOpen(0, 1), "local damping (0.157: about 5 % of critical) [-]")
            .real("run.timeStepSafety", defaults.timeStepSafety, openRange(0, 1), "time step as a fraction of the critical one [-]")
            .choice("creep.baseline", "zeroLoad", {"zeroLoad", "none"},
                    "zeroLoad: first the same run without the fastener load (the sleeper's own weight only), so "
                    "the settlement is also reported net of the bed's creep; none: the loaded run alone (half the cost)")
            .choice("breakage.zone", "everywhere", {"everywhere", "nearSleeper", "box"},
                    "everywhere: every particle can break; nearSleeper: only the particles whose mass centre lies in "
                    "a box around the sleeper (breakage.zoneMargin beyond its ends and sides, breakage.zoneDepth below "
                    "its base, up to its top) stay bonded; box: the same in breakage.zoneBox. The others run as rigid "
                    "clumps of the same spheres and mass (no bond forces, no breaks) and are clusters again in the "
                    "written state")
            .text("breakage.zoneBox", "", "for breakage.zone = box: 'xmin ymin zmin xmax ymax zmax' of the zone [m]")
            .real("breakage.zoneMargin", 0.1, closed(0, 100), "how far the breakage zone reaches beyond the sleeper's ends and sides [m]")
            .real("breakage.zoneDepth", 0.15, openRange(0, 100), "how far the breakage zone reaches below the sleeper's base [m]")
            .integer("output.samplesPerCycle", defaults.samplesPerCycle, closed(4, 1e5), "time-series rows per cycle [-]")
            .integer("output.snapshotEvery", defaults.snapshotEvery, closed(0, 1e6), "cycles between snapshots; 0: first and last only [-]")
            .integer("output.checkpointEvery", defaults.checkpointEvery, closed(0, 1e6), "cycles between checkpoints; 0: none [-]")
            .text("monitor.points", "",
                  "points 'x y z; ...' whose nearest ballast particle is followed (velocity, acceleration) [m]");
        return s;
    }();
    return schema;
}

std::vector<core::Vec3> readPoints(const std::string& text, const std::string& where, const std::string& key) {
    std::vector<core::Vec3> points;
    std::stringstream list(text);
    std::string item;
    while (std::getline(list, item, ';')) {
        if (item.find_first_not_of(" \t") == std::string::npos) continue;
        std::istringstream in(item);
        core::Vec3 p;
        std::string rest;
        if (!(in >> p.x() >> p.y() >> p.z()) || (in >> rest))
            throw InputError(where + ": " + key + ": '" + item + "' is not a point 'x y z'");
        points.push_back(p);
    }
    return points;
}

ballast::CyclicSettings readSettings(tool::Context& ctx, const geometry::BedSection& section) {
    const config::Dictionary& d = ctx.dictionary("system/runCyclicDict");
    ballast::CyclicSettings s;
    s.frequency = d.real("load.frequency");
    s.cycles = static_cast<int>(d.integer("load.cycles"));
    const double perFastener =
        d.real("load.amplitude") / d.choice<double>("load.amplitudePer", {{"sleeper", 4.0}, {"fastener", 1.0}});
    if (d.choice<bool>("load.spectrum", {{"table", true}, {"formula", false}})) {
        const fs::path file = ctx.caseDirectory().root() / "constant" / "load.csv";
        std::ifstream in(file);
        if (!in) throw InputError("constant/load.csv: the load table is missing (load.spectrum = table in system/runCyclicDict)");
        std::stringstream text;
        text << in.rdbuf();
        s.load = ballast::readLoadTable(text.str(), "constant/load.csv");
    } else {
        s.load = ballast::FastenerLoad::sine(perFastener, s.frequency);
    }
    s.sleeperDofs = d.choice<unsigned>("sleeper.restraint", {{"rails", s.sleeperDofs}, {"free", core::FreeDofs}});
    s.damping = d.real("run.damping");
    s.timeStepSafety = d.real("run.timeStepSafety");
    s.samplesPerCycle = static_cast<int>(d.integer("output.samplesPerCycle"));
    s.snapshotEvery = static_cast<int>(d.integer("output.snapshotEvery"));
    s.checkpointEvery = static_cast<int>(d.integer("output.checkpointEvery"));
    s.monitors = readPoints(d.text("monitor.points"), "system/runCyclicDict", "monitor.points");
    for (const core::Vec3& p : s.monitors)
        if (!section.full().contains({p.x(), p.z()}) || p.y() < 0 || p.y() > section.size().modelLength)
            throw InputError("system/runCyclicDict", "monitor.points",
                             formatNumber(p.x()) + " " + formatNumber(p.y()) + " " + formatNumber(p.z()),
                             "inside the bed: (x, z) in the section of constant/bedSection, 0 <= y <= section.modelLength");
    s.threads = ctx.threads();
    s.progressInterval = ctx.progressInterval();
    return s;
}

// The loaded run comes first: it holds the study's answers, so a long run shows its cost per loaded cycle
// in its first hours, not after the whole baseline. A checkpoint of the creep baseline holds
// kCreepInProgress; the finished loaded run then waits whole in the work folder (kLoadedRun, its wall
// time per cycle under kLoadedWallPerCycle), so a kill during the baseline never runs it again. The
// stage holds the baseline's per-cycle table under kCreepCycles; so did the loaded run's checkpoints of
// the versions that ran the baseline first, which still resume as such.
constexpr const char* kCreepInProgress = "cyclicCreepLeg";
constexpr const char* kCreepCycles = "cyclicCreepCycles";
constexpr const char* kLoadedRun = "loadedRun";
constexpr const char* kLoadedWallPerCycle = "cyclicWallPerCycle";

std::vector<double> flatten(const std::vector<std::vector<double>>& rows) {
    std::vector<double> values;
    for (const auto& r : rows) values.insert(values.end(), r.begin(), r.end());
    return values;
}

std::vector<std::vector<double>> creepCyclesFrom(const std::map<std::string, std::vector<double>>& numbers,
                                                 const std::string& where) {
    const auto found = numbers.find(kCreepCycles);
    if (found == numbers.end()) return {};
    const std::size_t width = ballast::cyclicCycleColumns().size();
    if (found->second.size() % width != 0)
        throw InputError(where + ": the table '" + kCreepCycles + "' does not hold whole rows; it is damaged");
    std::vector<std::vector<double>> rows;
    for (std::size_t k = 0; k < found->second.size(); k += width)
        rows.emplace_back(found->second.begin() + static_cast<std::ptrdiff_t>(k),
                          found->second.begin() + static_cast<std::ptrdiff_t>(k + width));
    return rows;
}

/// The run's snapshots and checkpoints, in the work folder that is kept until the stage is written.
class CyclicWork : public ballast::CyclicOutput {
public:
    CyclicWork(apps::CheckpointFolder& folder, const std::vector<std::vector<double>>& creepCycles)
        : folder_(folder), creepCycles_(creepCycles) {}

    void snapshot(int cycle, const core::Simulation& sim) override {
        fs::create_directories(snapshots());
        apps::CheckpointFolder::writeFolder(snapshots() / snapshotName(cycle), sim.saveState(), {});
    }

    void checkpoint(int cycle, const core::State& state, const ballast::CyclicRecord& record) override {
        std::map<std::string, std::vector<double>> numbers;
        record.store(numbers);
        if (!creepCycles_.empty()) numbers[kCreepCycles] = flatten(creepCycles_);
        folder_.checkpoint("cycle", cycle, state, numbers);
    }

    static std::string snapshotName(int cycle) {
        char name[32];
        std::snprintf(name, sizeof name, "cycle_%06d", cycle);
        return name;
    }
    fs::path snapshots() const { return folder_.folder() / "snapshots"; }

private:
    apps::CheckpointFolder& folder_;
    const std::vector<std::vector<double>>& creepCycles_;
};

/// The creep baseline keeps no snapshots; its checkpoints are marked as its own.
class CreepWork : public ballast::CyclicOutput {
public:
    explicit CreepWork(apps::CheckpointFolder& folder) : folder_(folder) {}
    void snapshot(int, const core::Simulation&) override {}
    void checkpoint(int cycle, const core::State& state, const ballast::CyclicRecord& record) override {
        std::map<std::string, std::vector<double>> numbers;
        record.store(numbers);
        numbers[kCreepInProgress] = {1.0};
        folder_.checkpoint("creep cycle", cycle, state, numbers);
    }

private:
    apps::CheckpointFolder& folder_;
};

/// The same cycles with no fastener load, from the same state: how far the sleeper sinks under its own
/// weight alone while the bed creeps. Subtracted from the loaded run's settlement it leaves what the load
/// did (the two runs differ in the load only, so what they share, the creep, cancels to first order).
std::vector<std::vector<double>> runCreepBaseline(const core::State& start, const ballast::SleeperRecord& sleeper,
                                                  const ballast::CyclicSettings& loaded, ballast::CyclicRecord& record,
                                                  apps::CheckpointFolder& folder) {
    ballast::CyclicSettings settings = loaded;
    settings.load = ballast::FastenerLoad::sine(0.0, loaded.frequency);
    settings.monitors.clear();
    settings.progressLabel = "creep baseline (no load), cycles";
    folder.setNamePrefix("creep_");
    CreepWork work(folder);
    if (record.cyclesDone == 0) Log::instance().line("the creep baseline: the same cycles without the fastener load");
    Stopwatch clock;
    ballast::runCyclic(start, sleeper, settings, record, work);
    const auto& last = record.cycles.back();
    char line[240];
    std::snprintf(line, sizeof line, "creep baseline after %d cycles: settlement %.4g mm, broken bonds %g in tension and %g in shear (%.3g s wall time)",
                  settings.cycles, 1e3 * last[2], last[6], last[7], clock.seconds());
    Log::instance().line(line);
    folder.setNamePrefix("");
    return record.cycles;
}

/// The breakage zone (nearSleeper): a box around the sleeper as it stands at the start, or none.
std::optional<geometry::Solid> breakageZone(tool::Context& ctx, const core::State& input, const ballast::SleeperRecord& sleeper) {
    const config::Dictionary& d = ctx.dictionary("system/runCyclicDict");
    const std::string kind = d.text("breakage.zone");
    if (kind == "everywhere") return std::nullopt;
    if (kind == "box") {
        std::istringstream in(d.text("breakage.zoneBox"));
        core::Vec3 lower, upper;
        std::string rest;
        if (!(in >> lower.x() >> lower.y() >> lower.z() >> upper.x() >> upper.y() >> upper.z()) || (in >> rest) ||
            !(lower.array() < upper.array()).all())
            throw InputError("system/runCyclicDict", "breakage.zoneBox", "'" + d.text("breakage.zoneBox") + "'",
                             "six numbers 'xmin ymin zmin xmax ymax zmax' [m] with each min below its max");
        return geometry::boxSolid(lower, upper, "breakage zone");
    }
    const geometry::Solid body = sleeper.solid(input);
    const double margin = d.real("breakage.zoneMargin"), depth = d.real("breakage.zoneDepth");
    const core::Vec3 lower = body.lower() - core::Vec3(margin, margin, depth);
    const core::Vec3 upper = body.upper() + core::Vec3(margin, margin, 0);
    return geometry::boxSolid(lower, upper, "breakage zone");
}

/// Inside the zone, or (across a periodic axis) one of its images next door.
std::function<bool(const core::Vec3&)> insideTheZone(const geometry::Solid& zone, const core::Settings& settings) {
    return [&zone, settings](const core::Vec3& centre) {
        if (zone.contains(centre)) return true;
        if (!settings.periodic()) return false;
        core::Vec3 shift = core::Vec3::Zero();
        shift[settings.periodicAxis] = settings.periodicLength;
        return zone.contains(centre + shift) || zone.contains(centre - shift);
    };
}

/// Refuse a zone that holds no ballast particle's centre, naming the key that placed it.
void requireParticlesIn(const geometry::Solid& zone, const core::State& input, int sleeperClump, const std::string& key) {
    const auto inside = insideTheZone(zone, input.settings);
    std::map<int, std::pair<core::Vec3, double>> centres;
    for (std::size_t k = 0; k < input.radius.size(); ++k) {
        if (input.group[k] < 0 || input.clump[k] == sleeperClump) continue;
        auto& [sum, mass] = centres[input.group[k]];
        if (mass == 0) sum.setZero();
        sum += input.mass[k] * input.position[k];
        mass += input.mass[k];
    }
    for (const auto& [group, c] : centres)
        if (inside(input.settings.wrapped(c.first / c.second))) return;
    const auto point = [](const core::Vec3& p) {
        return "(" + formatNumber(p.x()) + ", " + formatNumber(p.y()) + ", " + formatNumber(p.z()) + ")";
    };
    throw InputError("system/runCyclicDict", key, "a zone from " + point(zone.lower()) + " to " + point(zone.upper()) + " m",
                     "a zone that holds the mass centre of at least one ballast particle: it lies outside the bed");
}

void runCyclicLoad(tool::Context& ctx) {
    const geometry::BedSection section(apps::readBedSection(ctx.dictionary("constant/bedSection")), "constant/bedSection");
    ballast::CyclicSettings settings = readSettings(ctx, section);
    const bool creepBaseline =
        ctx.dictionary("system/runCyclicDict").choice<bool>("creep.baseline", {{"zeroLoad", true}, {"none", false}});
    caseio::StateExtras inputExtras;
    const core::State input = ctx.readInputState(&inputExtras);
    const ballast::SleeperRecord sleeper = ballast::loadSleeper(inputExtras.numbers, "stages/" + ctx.inputStage());
    const std::optional<geometry::Solid> zone = breakageZone(ctx, input, sleeper);
    if (zone) {
        const bool box = ctx.dictionary("system/runCyclicDict").text("breakage.zone") == "box";
        requireParticlesIn(*zone, input, sleeper.clump, box ? "breakage.zoneBox" : "breakage.zoneDepth");
        settings.breakable = insideTheZone(*zone, input.settings);
    }
    inputExtras.numbers.erase("cyclicStart"); // a run from an earlier runCyclic stage starts its own record
    inputExtras.numbers.erase(kCreepCycles);
    inputExtras.numbers.erase("breakageZone");
    inputExtras.numbers.erase("cyclicRigidForm");

    caseio::StageWriter stage(ctx.caseDirectory(), "runCyclic", ctx.overwrite());
    apps::CheckpointFolder folder(ctx.caseDirectory().root() / "stages" / ".runCyclic.work", inputExtras);
    ballast::CyclicRecord record, creepRecord;
    std::vector<std::vector<double>> creepCycles;
    core::State start = input, creepStart = input;
    std::optional<core::State> loadedFinal;
    double wallPerCycle = 0;
    const fs::path loadedRunFolder = folder.folder() / kLoadedRun;
    caseio::StateExtras saved;
    if (std::optional<core::State> resumed = folder.resumeOrStart(ctx, saved)) {
        const std::string where = folder.folder().string();
        if (saved.numbers.count(kCreepInProgress)) {
            creepStart = std::move(*resumed);
            creepRecord = ballast::CyclicRecord::load(saved.numbers, where);
            caseio::StateExtras loadedExtras;
            loadedFinal = caseio::readState(loadedRunFolder, &loadedExtras);
            record = ballast::CyclicRecord::load(loadedExtras.numbers, loadedRunFolder.string());
            const auto wall = loadedExtras.numbers.find(kLoadedWallPerCycle);
            if (wall == loadedExtras.numbers.end() || wall->second.size() != 1)
                throw InputError(loadedRunFolder.string() + ": the loaded run has no '" + kLoadedWallPerCycle + "'; it is damaged");
            wallPerCycle = wall->second[0];
            Log::instance().line("  the loaded run is done (" + std::to_string(record.cyclesDone) + " cycles); " +
                                 std::to_string(creepRecord.cyclesDone) + " cycles of the creep baseline done");
        } else {
            start = std::move(*resumed);
            record = ballast::CyclicRecord::load(saved.numbers, where);
            creepCycles = creepCyclesFrom(saved.numbers, where);
            Log::instance().line("  " + std::to_string(record.cyclesDone) + " cycles done");
        }
    }
    CyclicWork work(folder, creepCycles);
    const bool creepToRun = creepBaseline && creepCycles.empty();
    if (!loadedFinal) {
        Stopwatch clock;
        const int cyclesBefore = record.cyclesDone;
        loadedFinal = ballast::runCyclic(start, sleeper, settings, record, work);
        wallPerCycle = clock.seconds() / std::max(1, settings.cycles - cyclesBefore);
        if (creepToRun) {
            caseio::StateExtras kept = inputExtras;
            record.store(kept.numbers);
            kept.numbers[kLoadedWallPerCycle] = {wallPerCycle};
            apps::CheckpointFolder::writeFolder(loadedRunFolder, *loadedFinal, kept);
            // cycle 0 of the baseline: from here a kill does not run the loaded cycles again
            folder.setNamePrefix("creep_");
            CreepWork(folder).checkpoint(0, input, creepRecord);
        }
    }
    if (creepToRun) creepCycles = runCreepBaseline(creepStart, sleeper, settings, creepRecord, folder);
    const core::State& final = *loadedFinal;

    caseio::StateExtras extras = inputExtras;
    record.store(extras.numbers);
    if (!creepCycles.empty()) extras.numbers[kCreepCycles] = flatten(creepCycles);
    if (zone)
        extras.numbers["breakageZone"] = {zone->lower().x(), zone->lower().y(), zone->lower().z(),
                                          zone->upper().x(), zone->upper().y(), zone->upper().z()};
    extras.numbers["cyclicSettings"] = {settings.frequency, static_cast<double>(settings.cycles)};
    caseio::writeState(stage.folder(), final, extras);
    apps::writeCyclicReports(stage.reports(), record, creepCycles, settings, final, wallPerCycle);
    apps::linkSnapshots(work.snapshots(), stage.folder(), record);
    if (zone) apps::writeSolids(stage.folder() / "breakageZone.vtp", {&*zone});
    auto& info = ctx.stageInfo();
    const auto& lastCycle = record.cycles.back();
    info.set("cycles", std::to_string(settings.cycles));
    info.set("settlement", formatNumber(lastCycle[2]));
    info.set("brokenInTension", formatNumber(lastCycle[6]));
    info.set("brokenInShear", formatNumber(lastCycle[7]));
    if (!creepCycles.empty()) {
        info.set("creepSettlement", formatNumber(creepCycles.back()[2]));
        info.set("netSettlement", formatNumber(lastCycle[2] - creepCycles.back()[2]));
    }
    info.set("wallTimePerCycle", formatNumber(wallPerCycle));
    info.set("end", tool::timestamp());
    stage.commit(info);
    fs::remove_all(folder.folder());
}

} // namespace

int main(int argc, char** argv) {
    const tool::ToolSpec spec{"runCyclic",
                              "cyclic fastener load on the sleeper: settlement, contact forces, breakage",
                              "voidSleeper",
                              "runCyclic",
                              {&runCyclicDict(), &apps::bedSectionSchema()},
                              true};
    return tool::run(argc, argv, spec, runCyclicLoad);
}
