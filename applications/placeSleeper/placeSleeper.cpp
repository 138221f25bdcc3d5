// placeSleeper: remove the ballast inside the sleeper solid, build the sleeper as a rigid clump at its
// design level, fill cribs and shoulders to the section and relax. Reports sleeper mass, volume and
// sphere count, ballast removed and added, seating level and base contact coverage; checkpoints in the
// fill and the relaxation, which -resume continues from, bit for bit.
#include "CaseDictionaries.h"
#include "CheckpointFolder.h"
#include "StageReports.h"

#include "bdem/ballast/Cluster.h"
#include "bdem/ballast/SleeperPlacement.h"
#include "bdem/base/Error.h"
#include "bdem/base/Log.h"
#include "bdem/base/Random.h"
#include "bdem/caseio/StateFile.h"
#include "bdem/tool/Tool.h"

#include <cstdio>

using namespace bdem;

namespace {

const config::Schema& placeSleeperDict() {
    static const config::Schema schema = [] {
        using namespace config;
        // every default is the library's own, so the two cannot drift apart
        const ballast::SleeperPlacementSettings defaults{};
        Schema s("system/placeSleeperDict", "sleeper clump, crib and shoulder filling, relaxation");
        s.real("sleeper.sphereRadius", defaults.sphereRadius, positive(), "radius of the spheres that make the sleeper clump [m]")
            .real("sleeper.sphereSpacing", defaults.sphereSpacing, closed(0.25, 1.0),
                  "lattice spacing of the sleeper spheres in diameters; 1 = tangent, less gives a smoother surface [-]")
            .choice("removal.rule", "centroid", {"centroid", "anySphere"},
                    "centroid: particles whose centroid lies in the sleeper solid go, and the sleeper starts on "
                    "what stays and seats itself; anySphere: every particle reaching into the solid goes and the "
                    "sleeper starts at its design level")
            .real("removal.tolerance", defaults.removalTolerance, halfOpen(0, 1),
                  "anySphere: a ballast sphere may reach this fraction of its radius into the solid and stay [-]")
            .real("fill.densityScale", defaults.densityScale, atLeast(1), "mass scaling of the filling particles while they settle [-]")
            .real("fill.overfill", defaults.overfill, closed(1, 5),
                  "mass dropped over the mass the cribs and shoulders hold at the bed's solid fraction [-]")
            .real("fill.damping", defaults.fillDamping, halfOpen(0, 1), "local damping while filling [-]")
            .real("fill.ratio", defaults.fillRatio, positive(), "filling ends below this unbalanced-force ratio [-]")
            .real("fill.maxTime", defaults.fillMaxTime, positive(), "longest simulated filling after the highest particle could have landed (it goes on to the trimming after this even when the ratio was not reached) [s]")
            .choice("relax.sleeper", "free", {"free", "held"},
                    "free: the sleeper seats itself under its weight in the final relaxation; held: it stays where it was built")
            .real("relax.sleeperSpeed", defaults.sleeperSpeed, nonNegative(),
                  "a free sleeper is at rest when no point of it moves faster than this; the relaxation ends only then "
                  "(0: on the bed's criteria alone) [m/s]");
        apps::addRelaxationKeys(s);
        s.integer("output.checkpointEvery", defaults.checkpointEvery, closed(0, 1e7),
                  "convergence checks between checkpoints within the fill and a bonded relaxation, which -resume "
                  "continues from (there is one at the end of every phase too); 0: only those [-]");
        return s;
    }();
    return schema;
}

ballast::SleeperPlacementSettings readSettings(const config::Dictionary& d, int threads, double progress) {
    ballast::SleeperPlacementSettings s;
    s.sphereRadius = d.real("sleeper.sphereRadius");
    s.sphereSpacing = d.real("sleeper.sphereSpacing");
    s.removal = d.choice<ballast::RemovalRule>(
        "removal.rule", {{"anySphere", ballast::RemovalRule::AnySphere}, {"centroid", ballast::RemovalRule::Centroid}});
    s.removalTolerance = d.real("removal.tolerance");
    s.densityScale = d.real("fill.densityScale");
    s.overfill = d.real("fill.overfill");
    s.fillDamping = d.real("fill.damping");
    s.fillRatio = d.real("fill.ratio");
    s.fillMaxTime = d.real("fill.maxTime");
    s.sleeperFree = d.choice<bool>("relax.sleeper", {{"free", true}, {"held", false}});
    s.sleeperSpeed = d.real("relax.sleeperSpeed");
    s.relax = apps::readRelaxation(d, threads, progress);
    s.checkpointEvery = static_cast<int>(d.integer("output.checkpointEvery"));
    return s;
}

void writeReport(const std::filesystem::path& out, const ballast::SleeperPlacementResult& r, const ballast::BaseSupport& support) {
    caseio::CsvTable summary({{"sleeper mass", "kg"}, {"sleeper volume", "m^3"}, {"sleeper spheres", "-"},
                              {"clusters removed", "-"}, {"mass removed", "kg"}, {"clusters added", "-"},
                              {"mass added", "kg"}, {"design level", "m"}, {"start level", "m"}, {"seating level", "m"},
                              {"base coverage", "-"}, {"bonds broken while relaxing", "-"}, {"sleeper speed", "m/s"}});
    summary.addRow({r.sleeperMass, r.sleeperVolume, static_cast<double>(r.sleeperSpheres),
                    static_cast<double>(r.clustersRemoved), r.massRemoved, static_cast<double>(r.clustersAdded),
                    r.massAdded, r.sleeper.designLevel, r.startLevel, r.seatingLevel, support.coverage,
                    static_cast<double>(r.bondsBrokenWhileRelaxing), r.sleeperSpeed});
    summary.write(out / "summary.csv");
    apps::writePhases(out, r.phases);
    apps::writeBaseSupport(out, support, "Base support after placing the sleeper");
    char text[400];
    std::snprintf(text, sizeof text,
                  "\nsleeper: mass %.1f kg, volume %.4g m^3, %zu spheres\n"
                  "ballast: %zu particles (%.1f kg) removed, %zu (%.1f kg) added to cribs and shoulders\n"
                  "seating: base at %.5f m (design %.5f m, %+.2f mm)",
                  r.sleeperMass, r.sleeperVolume, r.sleeperSpheres, r.clustersRemoved, r.massRemoved, r.clustersAdded,
                  r.massAdded, r.seatingLevel, r.sleeper.designLevel, 1e3 * (r.seatingLevel - r.sleeper.designLevel));
    Log::instance().line(text);
}

void place(tool::Context& ctx) {
    const ballast::MaterialSet materials = apps::readMaterials(ctx.dictionary("constant/materials"));
    const geometry::BedSection section(apps::readBedSection(ctx.dictionary("constant/bedSection")), "constant/bedSection");
    const auto [solid, fasteners] = apps::readSleeper(ctx.dictionary("constant/sleeper"), ctx.caseDirectory().root());
    ballast::requireSleeperFits(solid, section); // before the bed is read: a case that cannot work fails at once
    const config::Dictionary& dict = ctx.dictionary("system/placeSleeperDict");
    const auto settings = readSettings(dict, ctx.threads(), ctx.progressInterval());

    caseio::StateExtras input, gradation;
    const core::State bed = ctx.readInputState(&input);
    const core::State templatesState = caseio::readState(ctx.caseDirectory().stage("generateGradation"), &gradation);
    const auto templates = ballast::templatesFromState(templatesState, gradation.numbers["sieveSize"]);
    Random rng(static_cast<std::uint64_t>(ctx.control().integer("run.seed")));
    rng.restore(input.rng);

    caseio::StageWriter stage(ctx.caseDirectory(), "placeSleeper", ctx.overwrite());
    apps::ChainCheckpoints checkpoints(ctx, "placeSleeper", input);
    const auto result = ballast::placeSleeper(bed, templates, section, materials, solid, fasteners, settings, rng,
                                              checkpoints.checkpoints());

    core::Simulation sim;
    sim.loadState(result.state);
    const geometry::Solid placed = result.sleeper.solid(result.state);
    const auto support = ballast::baseSupport(ballast::sleeperContacts(sim, result.sleeper), placed.lower().x(),
                                              placed.upper().x(), dict.real("report.supportBin"));
    caseio::StateExtras extras;
    extras.numbers = input.numbers;
    ballast::storeSleeper(result.sleeper, extras.numbers);
    extras.rng = rng.state();
    caseio::writeState(stage.folder(), result.state, extras);
    apps::writeSolids(stage.folder() / "sleeper.vtp", {&placed});
    writeReport(stage.reports(), result, support);
    auto& info = ctx.stageInfo();
    info.set("sleeperMass", formatNumber(result.sleeperMass));
    info.set("sleeperSpheres", std::to_string(result.sleeperSpheres));
    info.set("clustersRemoved", std::to_string(result.clustersRemoved));
    info.set("clustersAdded", std::to_string(result.clustersAdded));
    info.set("seatingLevel", formatNumber(result.seatingLevel));
    info.set("baseCoverage", formatNumber(support.coverage));
    info.set("end", tool::timestamp());
    stage.commit(info);
    checkpoints.finished();
}

} // namespace

int main(int argc, char** argv) {
    const tool::ToolSpec spec{"placeSleeper",
                              "place the sleeper on the bed, fill cribs and shoulders, relax",
                              "packBed",
                              "placeSleeper",
                              {&placeSleeperDict(), &apps::sleeperSchema(), &apps::materialsSchema(), &apps::bedSectionSchema()},
                              true};
    return tool::run(argc, argv, spec, place);
}
