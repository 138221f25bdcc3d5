// pushLateral: the quasi-static lateral push of the sleeper along its length; the ballast's resistance
// against displacement, split into base, crib and shoulder, and its value at the report displacement;
// checkpoints that -resume continues from, bit for bit.
#include "CaseDictionaries.h"
#include "CheckpointFolder.h"
#include "StageReports.h"

#include "bdem/ballast/LoadTests.h"
#include "bdem/base/Error.h"
#include "bdem/base/Log.h"
#include "bdem/caseio/Plot.h"
#include "bdem/caseio/StateFile.h"
#include "bdem/tool/Tool.h"

#include <cstdio>

using namespace bdem;

namespace {

const config::Schema& pushLateralDict() {
    static const config::Schema schema = [] {
        using namespace config;
        // every default is the library's own, so the two cannot drift apart
        const ballast::LateralSettings defaults{};
        Schema s("system/pushLateralDict", "quasi-static lateral push of the sleeper along its length");
        s.real("push.rate", defaults.rate, openRange(0, 10), "sleeper speed along its length (+x) [m/s]")
            // a push of more than a metre is no longer a resistance test; the bound keeps the step count finite
            .real("push.displacement", defaults.finalDisplacement, openRange(0, 1), "final displacement [m]")
            .choice("push.vertical", "free", {"free", "held"}, "vertical motion of the sleeper during the push")
            .real("push.damping", defaults.damping, halfOpen(0, 1), "local damping (quasi-static) [-]")
            .integer("push.samples", defaults.samples, closed(10, 1e6), "resistance samples over the push [-]")
            .choice("push.particles", "bonded", {"bonded", "rigid"},
                    "ballast particles as bonded clusters (bonds can break) or as rigid clumps (cheaper; no breakage)")
            .choice("push.ends", "mirror", {"mirror", "unfold"},
                    "with section.ends = mirror: push the half bay between the mirror planes, which the push keeps "
                    "symmetric (mirror), or the whole periodic bay unfolded from it (unfold: twice the spheres)")
            .real("run.timeStepSafety", defaults.timeStepSafety, openRange(0, 1), "time step as a fraction of the critical one [-]")
            .integer("output.checkpointEvery", defaults.checkpointEvery, closed(0, 1e6),
                     "samples between checkpoints that -resume continues from; 0: none [-]")
            .real("report.displacement", defaults.reportAt, openRange(0, 1), "displacement at which the resistance is reported [m]")
            .real("report.window", defaults.reportWindow, positive(),
                  "the reported resistance is the mean of the samples within this span around report.displacement [m]");
        return s;
    }();
    return schema;
}

ballast::LateralSettings readSettings(tool::Context& ctx) {
    const config::Dictionary& d = ctx.dictionary("system/pushLateralDict");
    ballast::LateralSettings s;
    s.rate = d.real("push.rate");
    s.finalDisplacement = d.real("push.displacement");
    s.verticalFree = d.choice<bool>("push.vertical", {{"free", true}, {"held", false}});
    s.damping = d.real("push.damping");
    s.samples = static_cast<int>(d.integer("push.samples"));
    s.rigidParticles = d.choice<bool>("push.particles", {{"rigid", true}, {"bonded", false}});
    s.timeStepSafety = d.real("run.timeStepSafety");
    s.checkpointEvery = static_cast<int>(d.integer("output.checkpointEvery"));
    s.reportAt = d.real("report.displacement");
    s.reportWindow = d.real("report.window");
    if (s.reportAt + 0.5 * s.reportWindow > s.finalDisplacement)
        throw InputError("system/pushLateralDict", "report.displacement", formatNumber(s.reportAt),
                         "report.displacement + report.window / 2 <= push.displacement (" + formatNumber(s.finalDisplacement) + " m)");
    s.threads = ctx.threads();
    s.progressInterval = ctx.progressInterval();
    return s;
}

void writeReport(const std::filesystem::path& folder, const ballast::LateralResult& r, const ballast::LateralSettings& s) {
    caseio::CsvTable curve({{"displacement", "m"}, {"vertical displacement", "m"}, {"resistance", "N"}, {"base", "N"},
                            {"crib", "N"}, {"shoulder", "N"}, {"top", "N"}, {"unassigned", "N"}});
    caseio::PlotSeries total("total", "lines"), base("base", "lines"), crib("crib", "lines"), shoulder("shoulder", "lines");
    for (const auto& p : r.samples) {
        curve.addRow({p.displacement, p.verticalDisplacement, p.total, p.base, p.crib, p.shoulder, p.top, p.other()});
        const std::pair<caseio::PlotSeries*, double> parts[] = {{&total, p.total}, {&base, p.base}, {&crib, p.crib}, {&shoulder, p.shoulder}};
        for (const auto& [series, value] : parts) {
            series->x.push_back(1e3 * p.displacement);
            series->y.push_back(1e-3 * value);
        }
    }
    curve.write(folder / "resistance.csv");
    const auto& a = r.atReport;
    caseio::CsvTable summary({{"report displacement", "m"}, {"resistance", "N"}, {"base", "N"}, {"crib", "N"}, {"shoulder", "N"},
                              {"top", "N"}, {"samples averaged", "-"}, {"rate", "m/s"}, {"steps", "-"}});
    summary.addRow({s.reportAt, a.total, a.base, a.crib, a.shoulder, a.top, static_cast<double>(r.samplesInWindow), s.rate,
                    static_cast<double>(r.steps)});
    summary.write(folder / "summary.csv");
    caseio::plotPng(folder / "resistance.png", {"Lateral ballast resistance", "sleeper displacement [mm]", "resistance [kN]",
                                                false, {total, base, crib, shoulder}});
    char line[240];
    std::snprintf(line, sizeof line, "\nresistance at %.3g mm: %.4g N (base %.4g, crib %.4g, shoulder %.4g, top %.3g; mean of %zu samples)",
                  1e3 * s.reportAt, a.total, a.base, a.crib, a.shoulder, a.top, r.samplesInWindow);
    Log::instance().line(line);
}

/// The push's checkpoints, in the work folder that is kept until the stage is written.
class PushCheckpoints : public ballast::LateralOutput {
public:
    explicit PushCheckpoints(apps::CheckpointFolder& folder) : folder_(folder) {}
    void checkpoint(int sample, const core::State& state, const ballast::LateralRecord& record) override {
        folder_.checkpoint("sample", sample, state, record);
    }

private:
    apps::CheckpointFolder& folder_;
};

void push(tool::Context& ctx) {
    const ballast::LateralSettings settings = readSettings(ctx);
    const bool unfoldEnds = ctx.dictionary("system/pushLateralDict").choice<bool>("push.ends", {{"unfold", true}, {"mirror", false}});
    caseio::StateExtras extras;
    // the push along the sleeper breaks the centreline's symmetry (plane bit 0), not the symmetry about
    // the sleeper's mid-plane that the mirror ends stand for
    constexpr unsigned centreline = 1u, mirrorEnds = 2u | 16u;
    const core::State stored = ctx.readInputState(&extras);
    const auto [input, sleeper] = ballast::unfoldScene(stored, ballast::loadSleeper(extras.numbers, "stages/" + ctx.inputStage()),
                                                       centreline | (unfoldEnds ? mirrorEnds : 0u));
    ballast::storeSleeper(sleeper, extras.numbers);

    caseio::StageWriter stage(ctx.caseDirectory(), "pushLateral", ctx.overwrite());
    apps::CheckpointFolder folder(ctx.caseDirectory().root() / "stages" / ".pushLateral.work", extras);
    PushCheckpoints checkpoints(folder);
    ballast::LateralRecord record;
    caseio::StateExtras saved;
    const std::optional<core::State> resumed = folder.resumeOrStart(ctx, saved);
    if (resumed) {
        record = ballast::LateralRecord::load(saved.numbers, folder.folder().string());
        Log::instance().line("  " + std::to_string(record.samples.size()) + " of " + std::to_string(settings.samples) + " samples done");
    }
    const ballast::LateralResult result =
        ballast::pushLateral(input, sleeper, settings, record, &checkpoints, resumed ? &*resumed : nullptr);

    caseio::writeState(stage.folder(), result.state, extras);
    const geometry::Solid now = sleeper.solid(result.state);
    apps::writeSolids(stage.folder() / "sleeper.vtp", {&now});
    writeReport(stage.reports(), result, settings);
    auto& info = ctx.stageInfo();
    info.set("resistanceAtReport", formatNumber(result.atReport.total));
    info.set("end", tool::timestamp());
    stage.commit(info);
    std::filesystem::remove_all(folder.folder());
}

} // namespace

int main(int argc, char** argv) {
    const tool::ToolSpec spec{"pushLateral",
                              "quasi-static lateral push of the sleeper: resistance split into base, crib and shoulder",
                              "voidSleeper",
                              "pushLateral",
                              {&pushLateralDict()},
                              true};
    return tool::run(argc, argv, spec, push);
}
