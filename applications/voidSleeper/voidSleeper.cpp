// voidSleeper: remove the ballast in the void regions under the sleeper (a named support case or boxes
// and meshes) and relax. `normal` writes the stage unchanged, so every case runs the same chain.
// Checkpoints in and after each relaxation pass, which -resume continues from, bit for bit.
#include "CaseDictionaries.h"
#include "CheckpointFolder.h"
#include "StageReports.h"

#include "bdem/ballast/SleeperPlacement.h"
#include "bdem/base/Error.h"
#include "bdem/base/Log.h"
#include "bdem/caseio/StateFile.h"
#include "bdem/tool/Tool.h"

#include <cstdio>
#include <sstream>

using namespace bdem;

namespace {

const config::Schema& voidSleeperDict() {
    static const config::Schema schema = [] {
        using namespace config;
        // every default is the library's own, so the two cannot drift apart
        const ballast::VoidSettings defaults{};
        Schema s("system/voidSleeperDict", "void regions under the sleeper (the support cases) and relaxation");
        s.choice("void.case", "normal", {"normal", "endsHanging", "middleHanging", "endsAndMiddleHanging", "custom"},
                 "support case of the reference study (Fig. 6), or custom: void.boxes and void.meshes")
            .real("void.unsupportedLength", 0.8, positive(),
                  "total unsupported length of a named case: ends half each; middle all; ends a quarter each plus "
                  "middle a half [m]")
            .real("void.depth", 0.05, positive(), "depth of a named void below the sleeper base [m]")
            .real("void.width", 0.0, nonNegative(), "width of a named void across the sleeper; 0: the sleeper base width [m]")
            .text("void.boxes", "",
                  "custom: boxes 'x0 x1 y0 y1 z0 z1; ...' in the sleeper frame (x from its centre along it, y from "
                  "its centre line, z from its base, up positive) [m]")
            .text("void.meshes", "", "custom: closed OFF/STL meshes (files relative to the case, space separated), sleeper frame [-]")
            .choice("void.removal", "anySphere", {"anySphere", "centroid"},
                    "which particles go: those with any part of a sphere in a region, or those whose centroid is in it")
            .integer("void.passes", defaults.maxPasses, closed(1, 100),
                     "relaxations after which particles may still roll into a void and be removed; more is an error [-]")
            .choice("relax.sleeper", "held", {"held", "free"},
                    "held: the sleeper stays where it is while the bed settles around the voids; free: it may follow");
        apps::addRelaxationKeys(s);
        s.integer("output.checkpointEvery", defaults.checkpointEvery, closed(0, 1e7),
                  "convergence checks between checkpoints within a bonded relaxation, which -resume continues from "
                  "(there is one at the end of every phase too); 0: only those [-]");
        return s;
    }();
    return schema;
}

/// From the sleeper frame (centre, centre line, base) to the world.
core::Vec3 sleeperFrameOrigin(const geometry::Solid& sleeper) {
    return core::Vec3(0.5 * (sleeper.lower().x() + sleeper.upper().x()), 0.5 * (sleeper.lower().y() + sleeper.upper().y()),
                      sleeper.lower().z());
}

std::vector<ballast::VoidRegion> customVoids(tool::Context& ctx, const geometry::Solid& sleeper) {
    const config::Dictionary& d = ctx.dictionary("system/voidSleeperDict");
    const core::Vec3 origin = sleeperFrameOrigin(sleeper);
    std::vector<ballast::VoidRegion> regions;
    std::stringstream boxes(d.text("void.boxes"));
    std::string item;
    while (std::getline(boxes, item, ';')) {
        if (item.find_first_not_of(" \t") == std::string::npos) continue;
        std::istringstream in(item);
        double v[6];
        for (double& x : v)
            if (!(in >> x))
                throw InputError("system/voidSleeperDict: void.boxes: '" + item + "' is not a box 'x0 x1 y0 y1 z0 z1'");
        const std::string name = "box" + std::to_string(regions.size() + 1);
        if (!(v[1] > v[0] && v[3] > v[2] && v[5] > v[4]))
            throw InputError("system/voidSleeperDict: void.boxes: box '" + item + "' needs x0 < x1, y0 < y1 and z0 < z1");
        regions.push_back({name, geometry::boxSolid(origin + core::Vec3(v[0], v[2], v[4]),
                                                    origin + core::Vec3(v[1], v[3], v[5]), name)});
    }
    std::istringstream meshes(d.text("void.meshes"));
    std::string file;
    while (meshes >> file) {
        const geometry::Solid mesh = geometry::readSolid(ctx.caseDirectory().root() / file);
        regions.push_back({file, mesh.transformed(core::Mat3::Identity(), origin)});
    }
    if (regions.empty())
        throw InputError("system/voidSleeperDict: void.case is 'custom' but void.boxes and void.meshes define no region");
    return regions;
}

/// A mirrored model (the centreline, section.symmetry; the sleeper's mid-plane, section.ends = mirror)
/// stands for a scene symmetric about its planes, so the voids it is given must be too. A region wholly on
/// the model's side of a plane stands for itself and its mirror image; one across the plane must be its
/// own mirror image (judged by its bounding box); one beyond the plane would remove nothing, one across it
/// unevenly would model another void than the one asked for: both are refused, naming the region.
void requireSymmetricAboutTheMirror(const std::vector<ballast::VoidRegion>& regions, const core::Settings& settings) {
    for (int axis : {0, 1}) {
        if (!(settings.mirrorPlanes & (1 << axis))) continue;
        const double plane = settings.mirrorLower[axis];
        const char* name = axis == 0 ? "x" : "y";
        for (const auto& region : regions) {
            const double lower = region.solid.lower()[axis] - plane, upper = region.solid.upper()[axis] - plane;
            const double tolerance = 1e-9 * std::max(1.0, upper - lower);
            if (lower >= -tolerance || std::abs(lower + upper) <= tolerance) continue;
            const bool mesh = region.name.rfind("box", 0) != 0;
            throw InputError("system/voidSleeperDict", mesh ? "void.meshes" : "void.boxes",
                             region.name + " (" + name + " from " + formatNumber(lower) + " to " + formatNumber(upper) +
                                 " m from the plane)",
                             axis == 0 ? "in a half model (section.symmetry = centreline in constant/bedSection) a void on the "
                                         "model's side of the centreline (x >= 0, it stands for its mirror image too) or "
                                         "symmetric about it; an uneven pattern needs the full model (section.symmetry = none)"
                                       : "with mirror ends (section.ends = mirror in constant/bedSection) a void on the "
                                         "model's side of the sleeper's mid-plane (y >= " + formatNumber(plane) +
                                         " m) or symmetric about it; an uneven pattern needs section.ends = walls or periodic");
        }
    }
}

ballast::VoidSettings readSettings(const config::Dictionary& d, int threads, double progress) {
    ballast::VoidSettings s;
    s.rule = d.choice<ballast::RemovalRule>(
        "void.removal", {{"centroid", ballast::RemovalRule::Centroid}, {"anySphere", ballast::RemovalRule::AnySphere}});
    s.sleeperHeld = d.choice<bool>("relax.sleeper", {{"held", true}, {"free", false}});
    s.maxPasses = static_cast<int>(d.integer("void.passes"));
    s.relax = apps::readRelaxation(d, threads, progress);
    s.checkpointEvery = static_cast<int>(d.integer("output.checkpointEvery"));
    return s;
}

void writeReport(const std::filesystem::path& out, const std::vector<ballast::VoidRegion>& regions, const ballast::VoidResult& r,
                 const ballast::BaseSupport& support) {
    caseio::CsvTable removed({{"region", "-"}, {"x from", "m"}, {"x to", "m"}, {"z from", "m"}, {"z to", "m"},
                              {"clusters removed", "-"}, {"mass removed", "kg"}});
    Log& log = Log::instance();
    std::size_t clusters = 0;
    double mass = 0;
    for (std::size_t k = 0; k < regions.size(); ++k) {
        const auto& s = regions[k].solid;
        removed.addRow({static_cast<double>(k + 1), s.lower().x(), s.upper().x(), s.lower().z(), s.upper().z(), static_cast<double>(r.clustersRemoved[k]),
                        r.massRemoved[k]});
        clusters += r.clustersRemoved[k];
        mass += r.massRemoved[k];
        char line[200];
        std::snprintf(line, sizeof line, "void %s: x %.4g to %.4g m, z %.4g to %.4g m: %zu particles, %.2f kg removed",
                      regions[k].name.c_str(), s.lower().x(), s.upper().x(), s.lower().z(), s.upper().z(),
                      r.clustersRemoved[k], r.massRemoved[k]);
        log.line(line);
    }
    removed.write(out / "removed.csv");
    caseio::CsvTable summary({{"regions", "-"}, {"clusters removed", "-"}, {"mass removed", "kg"},
                              {"relaxations", "-"}, {"base coverage", "-"}, {"unsupported length", "m"}, {"bonds broken while relaxing", "-"}});
    summary.addRow({static_cast<double>(regions.size()), static_cast<double>(clusters), mass, static_cast<double>(r.passes), support.coverage,
                    support.unsupportedLength, static_cast<double>(r.bondsBrokenWhileRelaxing)});
    summary.write(out / "summary.csv");
    if (!r.phases.empty()) apps::writePhases(out, r.phases);
    apps::writeBaseSupport(out, support, "Base support after removing the voids");
}

void makeVoids(tool::Context& ctx) {
    const geometry::BedSection section(apps::readBedSection(ctx.dictionary("constant/bedSection")), "constant/bedSection");
    const config::Dictionary& dict = ctx.dictionary("system/voidSleeperDict");
    const auto settings = readSettings(dict, ctx.threads(), ctx.progressInterval());
    caseio::StateExtras extras;
    const core::State placed = ctx.readInputState(&extras);
    const ballast::SleeperRecord sleeper = ballast::loadSleeper(extras.numbers, "stages/" + ctx.inputStage());
    const geometry::Solid solid = sleeper.solid(placed);

    const std::string caseName = dict.text("void.case");
    const std::vector<ballast::VoidRegion> regions =
        caseName == "custom" ? customVoids(ctx, solid)
                             : ballast::namedVoids(caseName, dict.real("void.unsupportedLength"), dict.real("void.depth"),
                                                   dict.real("void.width"), sleeper, placed);
    if (caseName == "custom") requireSymmetricAboutTheMirror(regions, placed.settings);
    for (const auto& region : regions) ballast::checkVoid(region, sleeper, placed, section);
    Log::instance().line("support case " + caseName + ": " + std::to_string(regions.size()) + " void region(s)");

    caseio::StageWriter stage(ctx.caseDirectory(), "voidSleeper", ctx.overwrite());
    apps::ChainCheckpoints checkpoints(ctx, "voidSleeper", extras);
    const ballast::VoidResult result = ballast::voidSleeper(placed, sleeper, regions, settings, checkpoints.checkpoints());

    core::Simulation sim;
    sim.loadState(result.state);
    const geometry::Solid now = sleeper.solid(result.state);
    const auto support = ballast::baseSupport(ballast::sleeperContacts(sim, sleeper), now.lower().x(), now.upper().x(),
                                              dict.real("report.supportBin"));
    std::vector<double> boxes; // the regions' bounds, for the breakage zones later
    for (const auto& region : regions)
        for (const core::Vec3& v : {region.solid.lower(), region.solid.upper()}) boxes.insert(boxes.end(), {v.x(), v.y(), v.z()});
    extras.numbers["voidBounds"] = boxes;
    caseio::writeState(stage.folder(), result.state, extras);
    std::vector<const geometry::Solid*> solids;
    for (const auto& region : regions) solids.push_back(&region.solid);
    if (!solids.empty()) apps::writeSolids(stage.folder() / "voids.vtp", solids);
    apps::writeSolids(stage.folder() / "sleeper.vtp", {&now});
    writeReport(stage.reports(), regions, result, support);
    auto& info = ctx.stageInfo();
    info.set("supportCase", caseName);
    info.set("voidRegions", std::to_string(regions.size()));
    info.set("baseCoverage", formatNumber(support.coverage));
    info.set("end", tool::timestamp());
    stage.commit(info);
    checkpoints.finished();
}

} // namespace

int main(int argc, char** argv) {
    const tool::ToolSpec spec{"voidSleeper",
                              "remove the ballast under parts of the sleeper (the support cases) and relax",
                              "placeSleeper",
                              "voidSleeper",
                              {&voidSleeperDict(), &apps::bedSectionSchema()},
                              true};
    return tool::run(argc, argv, spec, makeVoids);
}
