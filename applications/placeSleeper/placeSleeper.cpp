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
#include <sstream>

using namespace bdem;

namespace {

const config::Schema& sleeperSchema() {
    static const config::Schema schema = [] {
        using namespace config;
        const ballast::SleeperProfile defaults{}; // type III, as the library declares it
        Schema s("constant/sleeper", "the sleeper: type III profile (defaults) or a closed mesh; density in constant/materials");
        s.choice("sleeper.shape", "profile", {"profile", "mesh"},
                 "profile: the keys below; mesh: the closed triangle mesh in sleeper.mesh")
            .text("sleeper.mesh", "", "OFF or STL file relative to the case, base at its lowest z, centred on x = y = 0 [-]")
            .text("sleeper.fasteners", "",
                  "mesh only: fastener points 'x y z; x y z; ...' in the mesh frame; empty: those of the profile keys [m]")
            .real("profile.length", defaults.length, positive(), "sleeper length [m]")
            .real("profile.railSeatHeight", defaults.railSeatHeight, positive(), "height at the rail seats [m]")
            .real("profile.centreHeight", defaults.centreHeight, positive(), "height at the centre [m]")
            .real("profile.baseWidth", defaults.baseWidth, positive(), "width at the base [m]")
            .real("profile.topWidth", defaults.topWidth, positive(), "width at the top [m]")
            .real("profile.railSeat", defaults.railSeat, positive(), "distance of each rail seat centre from the sleeper centre [m]")
            .real("profile.centreLength", defaults.centreLength, positive(), "length of the centre part at the centre height [m]")
            .real("profile.fastenerOffset", defaults.fastenerOffset, positive(),
                  "distance of the two fasteners of a rail seat from its centre, along the sleeper; the height "
                  "tapers from the inner fastener to the centre part [m]");
        return s;
    }();
    return schema;
}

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
                    "free: the sleeper seats itself under its weight in the final relaxation; held: it stays where it was built");
        apps::addRelaxationKeys(s);
        s.integer("output.checkpointEvery", defaults.checkpointEvery, closed(0, 1e7),
                  "convergence checks between checkpoints within the fill and a bonded relaxation, which -resume "
                  "continues from (there is one at the end of every phase too); 0: only those [-]");
        return s;
    }();
    return schema;
}

ballast::SleeperProfile readProfile(const config::Dictionary& d) {
    ballast::SleeperProfile p;
    p.length = d.real("profile.length");
    p.railSeatHeight = d.real("profile.railSeatHeight");
    p.centreHeight = d.real("profile.centreHeight");
    p.baseWidth = d.real("profile.baseWidth");
    p.topWidth = d.real("profile.topWidth");
    p.railSeat = d.real("profile.railSeat");
    p.centreLength = d.real("profile.centreLength");
    p.fastenerOffset = d.real("profile.fastenerOffset");
    return p;
}

std::vector<core::Vec3> parsePoints(const std::string& text, const std::string& where) {
    std::vector<core::Vec3> points;
    std::stringstream all(text);
    std::string item;
    while (std::getline(all, item, ';')) {
        std::istringstream in(item);
        core::Vec3 p;
        if (!(in >> p.x() >> p.y() >> p.z()))
            throw InputError(where + ": '" + item + "' is not a point 'x y z'");
        points.push_back(p);
    }
    return points;
}

/// The solid in its own frame (base at z = 0, centred) and its fasteners.
std::pair<geometry::Solid, std::vector<core::Vec3>> readSleeper(tool::Context& ctx) {
    const config::Dictionary& d = ctx.dictionary("constant/sleeper");
    const ballast::SleeperProfile profile = readProfile(d);
    if (d.choice<bool>("sleeper.shape", {{"profile", true}, {"mesh", false}}))
        return {ballast::sleeperSolid(profile, "constant/sleeper"), ballast::fastenerPoints(profile)};
    const std::string file = d.text("sleeper.mesh");
    if (file.empty()) throw InputError("constant/sleeper: sleeper.shape is 'mesh' but sleeper.mesh names no file");
    const geometry::Solid mesh = geometry::readSolid(ctx.caseDirectory().root() / file);
    const std::string fasteners = d.text("sleeper.fasteners");
    auto points = fasteners.empty() ? ballast::fastenerPoints(profile)
                                    : parsePoints(fasteners, "constant/sleeper: sleeper.fasteners");
    const core::Vec3 shift(0, 0, -mesh.lower().z());
    for (auto& p : points) p += shift;
    return {mesh.transformed(core::Mat3::Identity(), shift), points};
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
    s.relax = apps::readRelaxation(d, threads, progress);
    s.checkpointEvery = static_cast<int>(d.integer("output.checkpointEvery"));
    return s;
}

void writeReport(const std::filesystem::path& out, const ballast::SleeperPlacementResult& r, const ballast::BaseSupport& support) {
    caseio::CsvTable summary({{"sleeper mass", "kg"}, {"sleeper volume", "m^3"}, {"sleeper spheres", "-"},
                              {"clusters removed", "-"}, {"mass removed", "kg"}, {"clusters added", "-"},
                              {"mass added", "kg"}, {"design level", "m"}, {"start level", "m"}, {"seating level", "m"},
                              {"base coverage", "-"}, {"bonds broken while relaxing", "-"}});
    summary.addRow({r.sleeperMass, r.sleeperVolume, static_cast<double>(r.sleeperSpheres),
                    static_cast<double>(r.clustersRemoved), r.massRemoved, static_cast<double>(r.clustersAdded),
                    r.massAdded, r.sleeper.designLevel, r.startLevel, r.seatingLevel, support.coverage,
                    static_cast<double>(r.bondsBrokenWhileRelaxing)});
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
    const auto [solid, fasteners] = readSleeper(ctx);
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
                              {&placeSleeperDict(), &sleeperSchema(), &apps::materialsSchema(), &apps::bedSectionSchema()},
                              true};
    return tool::run(argc, argv, spec, place);
}
