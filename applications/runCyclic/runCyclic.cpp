// runCyclic: the cyclic fastener load on the sleeper (F(t) = F0 (-1 - sin(2 pi f t - pi/2)) or a table),
// with settlement, contact forces, breakage, energy and monitor particles recorded; snapshots as a .pvd
// series; checkpoints that -resume continues from, bit for bit.
#include "CaseDictionaries.h"
#include "CyclicReports.h"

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
            .real("run.damping", 0.157, halfOpen(0, 1), "local damping (0.157: about 5 % of critical) [-]")
            .real("run.timeStepSafety", defaults.timeStepSafety, openRange(0, 1), "time step as a fraction of the critical one [-]")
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

/// The work folder of a run in progress: snapshots and checkpoints, kept until the stage is written so a
/// killed run can be resumed. A checkpoint is written under a temporary name, renamed, and only then
/// named in `latest`; the one before is removed after that, so `latest` always names a whole one.
class WorkFolder : public ballast::CyclicOutput {
public:
    WorkFolder(fs::path folder, caseio::StateExtras extras) : folder_(std::move(folder)), extras_(std::move(extras)) {}

    void startAfresh(const std::string& identity) {
        fs::remove_all(folder_);
        fs::create_directories(folder_ / "snapshots");
        caseio::writeFileAtomically(folder_ / "identity", identity);
    }

    /// The checkpoint to resume from, or empty when there is none.
    std::string latest() const {
        std::ifstream in(folder_ / "latest");
        std::string name;
        in >> name;
        return name.empty() || !fs::is_directory(folder_ / name) ? std::string() : name;
    }

    /// The settings and input the checkpoints were made with (Context::runIdentity).
    std::string identity() const {
        std::ifstream in(folder_ / "identity", std::ios::binary);
        return std::string((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    }

    core::State resume(caseio::StateExtras& extras) const { return caseio::readState(folder_ / latest(), &extras); }

    void snapshot(int cycle, const core::Simulation& sim) override {
        writeFolder(folder_ / "snapshots" / snapshotName(cycle), sim.saveState(), {});
    }

    void checkpoint(int cycle, const core::State& state, const ballast::CyclicRecord& record) override {
        caseio::StateExtras extras = extras_;
        record.store(extras.numbers);
        char name[40];
        std::snprintf(name, sizeof name, "checkpoint_%06d", cycle);
        const std::string previous = latest();
        writeFolder(folder_ / name, state, extras);
        caseio::writeFileAtomically(folder_ / "latest", std::string(name) + "\n");
        if (!previous.empty() && previous != name) fs::remove_all(folder_ / previous);
        Log::instance().line("checkpoint after cycle " + std::to_string(cycle) + ": " + (folder_ / name).string());
    }

    static std::string snapshotName(int cycle) {
        char name[32];
        std::snprintf(name, sizeof name, "cycle_%06d", cycle);
        return name;
    }
    const fs::path& folder() const { return folder_; }

private:
    static void writeFolder(const fs::path& target, const core::State& state, const caseio::StateExtras& extras) {
        const fs::path temp = target.string() + ".tmp";
        fs::remove_all(temp);
        caseio::writeState(temp, state, extras);
        fs::remove_all(target);
        caseio::renameStep(temp, target);
    }

    fs::path folder_;
    caseio::StateExtras extras_;
};

void runCyclicLoad(tool::Context& ctx) {
    const geometry::BedSection section(apps::readBedSection(ctx.dictionary("constant/bedSection")), "constant/bedSection");
    const ballast::CyclicSettings settings = readSettings(ctx, section);
    caseio::StateExtras inputExtras;
    const core::State input = ctx.readInputState(&inputExtras);
    const ballast::SleeperRecord sleeper = ballast::loadSleeper(inputExtras.numbers, "stages/" + ctx.inputStage());
    inputExtras.numbers.erase("cyclicStart"); // a run from an earlier runCyclic stage starts its own record

    caseio::StageWriter stage(ctx.caseDirectory(), "runCyclic", ctx.overwrite());
    WorkFolder work(ctx.caseDirectory().root() / "stages" / ".runCyclic.work", inputExtras);
    const std::string identity = ctx.runIdentity();
    ballast::CyclicRecord record;
    core::State start = input;
    Log& log = Log::instance();
    const std::string found = work.latest();
    if (ctx.resume() && !found.empty()) {
        const std::string changed = tool::resumeMismatch(work.identity(), identity);
        if (!changed.empty())
            throw InputError("-resume: the checkpoint " + (work.folder() / found).string() +
                             " was made with other settings or input (" + changed +
                             "); resume with the settings it was made with, or start again with -overwrite");
        caseio::StateExtras saved;
        start = work.resume(saved);
        record = ballast::CyclicRecord::load(saved.numbers, work.folder().string());
        log.line("resuming from " + found + " (" + std::to_string(record.cyclesDone) + " cycles done)");
    } else {
        if (ctx.resume()) log.line("no checkpoint to resume from in " + work.folder().string() + "; starting from cycle 0");
        if (!found.empty() && !ctx.overwrite())
            throw OverwriteRefused("an earlier run left the checkpoint " + (work.folder() / found).string() +
                                   "; it is kept. Continue it with -resume, or start again with -overwrite "
                                   "(which deletes it)");
        if (!found.empty()) log.line("-overwrite: deleting the earlier run's checkpoint " + found + " and starting from cycle 0");
        work.startAfresh(identity);
    }
    Stopwatch clock;
    const int cyclesBefore = record.cyclesDone;
    const core::State final = ballast::runCyclic(start, sleeper, settings, record, work);
    const double wallPerCycle = clock.seconds() / std::max(1, settings.cycles - cyclesBefore);

    caseio::StateExtras extras = inputExtras;
    record.store(extras.numbers);
    extras.numbers["cyclicSettings"] = {settings.frequency, static_cast<double>(settings.cycles)};
    caseio::writeState(stage.folder(), final, extras);
    apps::writeCyclicReports(stage.reports(), record, settings, final, wallPerCycle);
    apps::linkSnapshots(work.folder() / "snapshots", stage.folder(), record);
    auto& info = ctx.stageInfo();
    const auto& lastCycle = record.cycles.back();
    info.set("cycles", std::to_string(settings.cycles));
    info.set("settlement", formatNumber(lastCycle[2]));
    info.set("brokenInTension", formatNumber(lastCycle[6]));
    info.set("brokenInShear", formatNumber(lastCycle[7]));
    info.set("wallTimePerCycle", formatNumber(wallPerCycle));
    info.set("end", tool::timestamp());
    stage.commit(info);
    fs::remove_all(work.folder());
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
