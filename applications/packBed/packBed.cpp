// packBed: rain the particles of the gradation stage into the bed box, compact them with a plate, trim
// to the code cross-section and relax to equilibrium. Reports porosity, coordination and the profile;
// checkpoints at the end of every phase and within one, that -resume continues from, bit for bit.
#include "CaseDictionaries.h"
#include "CheckpointFolder.h"
#include "StageReports.h"

#include "bdem/ballast/BedMeasures.h"
#include "bdem/ballast/BedPacking.h"
#include "bdem/base/Error.h"
#include "bdem/base/Log.h"
#include "bdem/base/Random.h"
#include "bdem/caseio/Plot.h"
#include "bdem/caseio/StateFile.h"
#include "bdem/tool/Tool.h"

#include <cmath>
#include <cstdio>

using namespace bdem;

namespace {

const config::Schema& packBedDict() {
    static const config::Schema schema = [] {
        using namespace config;
        // every default is the library's own, so the two cannot drift apart
        const ballast::PackingSettings defaults{};
        Schema s("system/packBedDict", "gravity deposition, compaction, trimming and relaxation of the bed");
        s.real("packing.timeStepSafety", defaults.timeStepSafety, openRange(0, 1), "time step as a fraction of the critical one [-]")
            .real("packing.densityScale", defaults.densityScale, atLeast(1),
                  "mass scaling while raining and compacting, both quasi-static (1 = real density) [-]")
            .integer("packing.checkInterval", defaults.checkInterval, closed(1, 1e7), "steps between convergence checks [-]")
            .real("packing.kineticDecay", defaults.kineticDecay, openRange(0, 1),
                  "a phase ends only when its kinetic energy has fallen below this fraction of its peak [-]")
            .integer("placement.tries", defaults.placementTries, closed(1, 1e6), "random tries per particle before the level rises [-]")
            .real("placement.levelStep", defaults.placementLevelStep, positive(), "level rise after failed tries, in bounding radii [-]")
            .real("rain.damping", defaults.rainDamping, halfOpen(0, 1), "local damping while raining [-]")
            .real("rain.ratio", defaults.rainRatio, positive(), "rain ends below this unbalanced-force ratio [-]")
            .real("rain.maxTime", defaults.rainMaxTime, positive(), "longest simulated rain [s]")
            .choice("compaction.control", "force", {"force", "displacement", "none"},
                    "force: plate servo-controlled to compaction.pressure; displacement: plate driven down to "
                    "compaction.level; none: no plate")
            .real("compaction.pressure", defaults.compactionPressure, positive(), "plate pressure at the real density [Pa]")
            .real("compaction.level", defaults.compactionLevel, positive(), "final plate level for displacement control [m]")
            .real("compaction.speed", defaults.compactionSpeed, positive(), "plate speed limit [m/s]")
            .real("compaction.ratio", defaults.compactionRatio, positive(), "compaction ends below this unbalanced-force ratio [-]")
            .real("compaction.maxTime", defaults.compactionMaxTime, positive(), "longest simulated compaction [s]")
            .flag("relax.slopeWalls", defaults.slopeWalls,
                  "hold the trimmed side slopes with walls; free slopes creep, as 1:1.75 is steeper than the "
                  "friction angle atan(0.5)")
            .real("relax.damping", defaults.relaxDamping, halfOpen(0, 1), "local damping while relaxing [-]")
            .real("relax.ratio", defaults.relaxRatio, positive(),
                  "equilibrium: mean unbalanced force / mean contact force below this [-]")
            .real("relax.maxTime", defaults.relaxMaxTime, positive(),
                  "longest simulated time of each of the settle, unload and bonded relaxations, at the real bed's "
                  "pace: the unload phase (scaled masses under the real weight, so the real motion slowed down) may "
                  "run sqrt(packing.densityScale) times it; the bonded one ending neither at the ratio nor at rest "
                  "by creep is an error [s]");
        // settling, unloading and the bonded relaxation
        apps::addCreepKeys(s, {defaults.relaxCreepSpeed, defaults.relaxCreepWindow, defaults.relaxCreepRatio});
        s.integer("output.checkpointEvery", defaults.checkpointEvery, closed(0, 1e7),
                     "convergence checks between checkpoints within a phase, which -resume continues from (there is "
                     "one at the end of every phase too); 0: only those [-]")
            .real("report.profileBin", 0.0, nonNegative(), "bin width of the surface profile; 0: the mean particle size [m]");
        return s;
    }();
    return schema;
}

ballast::PackingSettings readSettings(const config::Dictionary& d, int threads, double progressInterval) {
    ballast::PackingSettings s;
    s.timeStepSafety = d.real("packing.timeStepSafety");
    s.densityScale = d.real("packing.densityScale");
    s.checkInterval = static_cast<int>(d.integer("packing.checkInterval"));
    s.checkpointEvery = static_cast<int>(d.integer("output.checkpointEvery"));
    s.kineticDecay = d.real("packing.kineticDecay");
    s.placementTries = static_cast<int>(d.integer("placement.tries"));
    s.placementLevelStep = d.real("placement.levelStep");
    s.rainDamping = d.real("rain.damping");
    s.rainRatio = d.real("rain.ratio");
    s.rainMaxTime = d.real("rain.maxTime");
    s.compaction = d.choice<ballast::CompactionControl>("compaction.control",
                                                        {{"force", ballast::CompactionControl::Force},
                                                         {"displacement", ballast::CompactionControl::Displacement},
                                                         {"none", ballast::CompactionControl::None}});
    s.compactionPressure = d.real("compaction.pressure");
    s.compactionLevel = d.real("compaction.level");
    s.compactionSpeed = d.real("compaction.speed");
    s.compactionRatio = d.real("compaction.ratio");
    s.compactionMaxTime = d.real("compaction.maxTime");
    s.slopeWalls = d.flag("relax.slopeWalls");
    s.relaxDamping = d.real("relax.damping");
    s.relaxRatio = d.real("relax.ratio");
    s.relaxMaxTime = d.real("relax.maxTime");
    const apps::CreepKeys creep = apps::readCreep(d);
    s.relaxCreepSpeed = creep.speed;
    s.relaxCreepWindow = creep.window;
    s.relaxCreepRatio = creep.ratio;
    s.threads = threads;
    s.progressInterval = progressInterval;
    return s;
}

void writeReport(const std::filesystem::path& out, const ballast::PackingResult& result, const ballast::BedMeasures& m,
                 const std::vector<ballast::ProfilePoint>& profile) {
    caseio::CsvTable summary({{"clusters", "-"}, {"spheres", "-"}, {"solid volume", "m^3"}, {"section porosity", "-"},
                              {"core porosity", "-"}, {"coordination", "-"}, {"sphere coordination", "-"},
                              {"mean particle size", "m"}, {"trimmed", "-"}, {"bonds broken while relaxing", "-"}});
    summary.addRow({static_cast<double>(m.clusters), static_cast<double>(m.spheres), m.solidVolume, m.sectionPorosity,
                    m.corePorosity, m.coordination, m.sphereCoordination, m.meanSieveSize,
                    static_cast<double>(result.trimmed), static_cast<double>(result.bondsBrokenWhileRelaxing)});
    summary.write(out / "summary.csv");
    apps::writePhases(out, result.phases);
    caseio::CsvTable profileTable({{"x", "m"}, {"surface", "m"}, {"target", "m"}, {"difference", "m"}});
    caseio::PlotSpec plot{"Bed surface against the target section", "x [m]", "z [m]", false, {}};
    caseio::PlotSeries surface("bed surface (highest sphere top)"), target("target section", "lines");
    for (const auto& p : profile) {
        profileTable.addRow({p.x, p.surface, p.target, p.surface - p.target});
        if (!std::isnan(p.surface)) {
            surface.x.push_back(p.x);
            surface.y.push_back(p.surface);
        }
        target.x.push_back(p.x);
        target.y.push_back(p.target);
    }
    profileTable.write(out / "profile.csv");
    plot.series = {target, surface};
    caseio::plotPng(out / "profile.png", plot);

    // a bed a few particles thick has hardly a point a mean size from every boundary: say so, not "nan"
    char core[160];
    if (std::isfinite(m.corePorosity))
        std::snprintf(core, sizeof core, "in the core %.4f (%zu samples)", m.corePorosity, m.coreSamples);
    else
        std::snprintf(core, sizeof core, "no core porosity (%zu sampled points a mean particle size from every boundary, 1000 needed)",
                      m.coreSamples);
    char text[480];
    std::snprintf(text, sizeof text,
                  "\nbed: %zu clusters, %zu spheres, solid %.4g m^3\n"
                  "porosity in the section %.4f, %s\n"
                  "coordination %.2f particles per particle, %.2f spheres of other particles per sphere",
                  m.clusters, m.spheres, m.solidVolume, m.sectionPorosity, core, m.coordination, m.sphereCoordination);
    Log::instance().line(text);
}

void pack(tool::Context& ctx) {
    const ballast::MaterialSet materials = apps::readMaterials(ctx.dictionary("constant/materials"));
    const geometry::BedSection section(apps::readBedSection(ctx.dictionary("constant/bedSection")), "constant/bedSection");
    // placeSleeper would refuse a bay too short for the sleeper, but only after hours of packing
    if (ctx.hasDictionary("constant/sleeper"))
        ballast::requireSleeperFits(
            apps::readSleeper(ctx.dictionary("constant/sleeper"), ctx.caseDirectory().root()).first, section);
    auto settings = readSettings(ctx.dictionary("system/packBedDict"), ctx.threads(), ctx.progressInterval());
    settings.gravity = ctx.control().real("run.gravity");
    settings.stepLimit = ctx.stepLimit();

    caseio::StateExtras input;
    const core::State templatesState = caseio::readState(ctx.caseDirectory().stage(ctx.inputStage()), &input);
    const std::vector<double>& sieveSizes = input.numbers["sieveSize"];
    const auto templates = ballast::templatesFromState(templatesState, sieveSizes);
    Random rng(static_cast<std::uint64_t>(ctx.control().integer("run.seed")));
    rng.restore(input.rng); // continue the gradation's stream

    caseio::StageWriter stage(ctx.caseDirectory(), "packBed", ctx.overwrite());
    apps::ChainCheckpoints checkpoints(ctx, "packBed", input);
    const ballast::PackingResult result = ballast::packBed(templates, section, materials, settings, rng, checkpoints.checkpoints());

    const auto measures = ballast::measureBed(result.state, section.base(), section.modelStart(), section.modelEnd(), sieveSizes,
                                              static_cast<std::uint64_t>(ctx.control().integer("run.seed")));
    const double bin = ctx.dictionary("system/packBedDict").real("report.profileBin");
    const auto profile = ballast::surfaceProfile(result.state, section.base(), bin > 0 ? bin : measures.meanSieveSize);

    caseio::StateExtras extras;
    extras.numbers["sieveSize"] = sieveSizes;
    extras.rng = rng.state();
    caseio::writeState(stage.folder(), result.state, extras);
    writeReport(stage.reports(), result, measures, profile);
    ctx.stageInfo().set("clusters", std::to_string(measures.clusters));
    ctx.stageInfo().set("spheres", std::to_string(measures.spheres));
    ctx.stageInfo().set("sectionPorosity", formatNumber(measures.sectionPorosity));
    ctx.stageInfo().set("coordination", formatNumber(measures.coordination));
    const ballast::PhaseReport& relax = result.phases.back();
    ctx.stageInfo().set("atRestBy", relax.atRestByCreep ? "creep" : "ratio");
    ctx.stageInfo().set("relaxRatio", formatNumber(relax.finalRatio));
    ctx.stageInfo().set("relaxCreepSpeed", formatNumber(relax.creepSpeed));
    ctx.stageInfo().set("end", tool::timestamp());
    stage.commit(ctx.stageInfo());
    checkpoints.finished();
}

} // namespace

int main(int argc, char** argv) {
    const tool::ToolSpec spec{"packBed",
                              "rain, compact, trim and relax the ballast bed",
                              "generateGradation",
                              "packBed",
                              {&packBedDict(), &apps::materialsSchema(), &apps::bedSectionSchema()},
                              true,
                              {&apps::sleeperSchema()}};
    return tool::run(argc, argv, spec, pack);
}
