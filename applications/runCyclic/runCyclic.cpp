// runCyclic: the cyclic fastener load on the sleeper (F(t) = F0 (-1 - sin(2 pi f t - pi/2)) or a table),
// with settlement, contact forces, breakage, energy and monitor particles recorded; snapshots as a .pvd
// series; checkpoints that -resume continues from, bit for bit.
#include "CaseDictionaries.h"
#include "CheckpointFolder.h"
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

/// The run's snapshots and checkpoints, in the work folder that is kept until the stage is written.
class CyclicWork : public ballast::CyclicOutput {
public:
    explicit CyclicWork(apps::CheckpointFolder& folder) : folder_(folder) {}

    void snapshot(int cycle, const core::Simulation& sim) override {
        fs::create_directories(snapshots());
        apps::CheckpointFolder::writeFolder(snapshots() / snapshotName(cycle), sim.saveState(), {});
    }

    void checkpoint(int cycle, const core::State& state, const ballast::CyclicRecord& record) override {
        folder_.checkpoint("cycle", cycle, state, record);
    }

    static std::string snapshotName(int cycle) {
        char name[32];
        std::snprintf(name, sizeof name, "cycle_%06d", cycle);
        return name;
    }
    fs::path snapshots() const { return folder_.folder() / "snapshots"; }

private:
    apps::CheckpointFolder& folder_;
};

void runCyclicLoad(tool::Context& ctx) {
    const geometry::BedSection section(apps::readBedSection(ctx.dictionary("constant/bedSection")), "constant/bedSection");
    const ballast::CyclicSettings settings = readSettings(ctx, section);
    caseio::StateExtras inputExtras;
    const core::State input = ctx.readInputState(&inputExtras);
    const ballast::SleeperRecord sleeper = ballast::loadSleeper(inputExtras.numbers, "stages/" + ctx.inputStage());
    inputExtras.numbers.erase("cyclicStart"); // a run from an earlier runCyclic stage starts its own record

    caseio::StageWriter stage(ctx.caseDirectory(), "runCyclic", ctx.overwrite());
    apps::CheckpointFolder folder(ctx.caseDirectory().root() / "stages" / ".runCyclic.work", inputExtras);
    CyclicWork work(folder);
    ballast::CyclicRecord record;
    core::State start = input;
    caseio::StateExtras saved;
    if (std::optional<core::State> resumed = folder.resumeOrStart(ctx, saved)) {
        start = std::move(*resumed);
        record = ballast::CyclicRecord::load(saved.numbers, folder.folder().string());
        Log::instance().line("  " + std::to_string(record.cyclesDone) + " cycles done");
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
    apps::linkSnapshots(work.snapshots(), stage.folder(), record);
    auto& info = ctx.stageInfo();
    const auto& lastCycle = record.cycles.back();
    info.set("cycles", std::to_string(settings.cycles));
    info.set("settlement", formatNumber(lastCycle[2]));
    info.set("brokenInTension", formatNumber(lastCycle[6]));
    info.set("brokenInShear", formatNumber(lastCycle[7]));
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
