// generateGradation: draw ballast particles from a sieve curve by mass and build each as a cluster of
// tangent spheres (tetrahedral growth). Writes the cluster templates and the achieved gradation.
#include "CaseDictionaries.h"

#include "bdem/ballast/Cluster.h"
#include "bdem/ballast/Gradation.h"
#include "bdem/base/Error.h"
#include "bdem/base/Log.h"
#include "bdem/base/Random.h"
#include "bdem/caseio/Plot.h"
#include "bdem/caseio/StateFile.h"
#include "bdem/tool/Tool.h"

using namespace bdem;

namespace {

const config::Schema& generateGradationDict() {
    static const config::Schema schema = [] {
        const ballast::ClusterRule defaults{};
        config::Schema s("system/generateGradationDict", "particle sizes and cluster shapes");
        s.text("curve.file", "constant/gradation.csv",
               "sieve curve (CSV: sieve size [mm], passing [%], optional lower/upper band [%]), relative to the "
               "case; 'specialGradeMidline' uses the TB/T 2140-2008 special grade midline")
            .choice("amount.basis", "bedSection", {"bedSection", "solidVolume"},
                    "bedSection: enough to fill the packing box (the base section's width at the formation, its "
                    "thickness and the model length); solidVolume: amount.solidVolume")
            .real("amount.solidVolume", 0.1, config::positive(), "solid volume of ballast to draw (basis solidVolume) [m^3]")
            .real("amount.porosity", 0.6, config::halfOpen(0, 1),
                  "expected porosity of the packed bed, counting the voids inside the clusters (basis bedSection) [-]")
            .real("amount.overfill", 1.15, config::atLeast(1),
                  "extra ballast so the compacted bed overfills the section before trimming [-]")
            .integer("clusters.minSpheres", defaults.minSpheres, config::closed(4, 1000), "spheres in a particle of the smallest size [-]")
            .integer("clusters.maxSpheres", defaults.maxSpheres, config::closed(4, 1000), "spheres in a particle of the largest size [-]")
            .real("clusters.smallestSize", defaults.smallestSize, config::positive(),
                  "lower end of the size interval below the first sieve [m]")
            .real("clusters.sizeScale", defaults.sizeScale, config::positive(),
                  "multiply every particle size by this (a speed/accuracy knob; 1 is the real gradation) [-]");
        return s;
    }();
    return schema;
}

void writeGradationReport(const std::filesystem::path& out, const ballast::SieveCurve& curve, double sizeScale,
                          const std::vector<ballast::ClusterTemplate>& particles, double density) {
    std::vector<double> sizes, masses;
    caseio::CsvTable table({{"particle", "-"}, {"sieve size", "m"}, {"spheres", "-"}, {"sphere radius", "m"}, {"mass", "kg"}});
    for (std::size_t p = 0; p < particles.size(); ++p) {
        sizes.push_back(particles[p].sieveSize / sizeScale);
        masses.push_back(density * particles[p].volume());
        table.addRow({static_cast<double>(p), particles[p].sieveSize, static_cast<double>(particles[p].centres.size()),
                      particles[p].radius, masses.back()});
    }
    table.write(out / "particles.csv");
    const std::vector<double> achieved = ballast::achievedPassing(curve, sizes, masses);
    const bool band = !curve.lower.empty();
    caseio::CsvTable grading({{"sieve size", "m"}, {"target passing", "%"}, {"achieved passing", "%"},
                              {"band lower", "%"}, {"band upper", "%"}});
    caseio::PlotSpec plot{"Gradation: achieved against target", "sieve size [mm]", "mass passing [%]", true, {}};
    caseio::PlotSeries target("target"), got("achieved"), limits("band", "band");
    Log& log = Log::instance();
    log.line("sieve [mm]   target [%]   achieved [%]");
    for (std::size_t k = 0; k < curve.size.size(); ++k) {
        grading.addRow({curve.size[k], curve.passing[k], achieved[k], band ? curve.lower[k] : NAN, band ? curve.upper[k] : NAN});
        target.x.push_back(curve.size[k] * 1e3);
        target.y.push_back(curve.passing[k]);
        got.x.push_back(curve.size[k] * 1e3);
        got.y.push_back(achieved[k]);
        if (band) {
            limits.x.push_back(curve.size[k] * 1e3);
            limits.yLow.push_back(curve.lower[k]);
            limits.yHigh.push_back(curve.upper[k]);
        }
        char line[96];
        std::snprintf(line, sizeof line, "%9.1f   %10.2f   %12.2f", curve.size[k] * 1e3, curve.passing[k], achieved[k]);
        log.line(line);
    }
    grading.write(out / "gradation.csv");
    if (band) plot.series.push_back(limits);
    plot.series.push_back(target);
    plot.series.push_back(got);
    caseio::plotPng(out / "gradation.png", plot);
}

/// The user wrote the key, not the resolved path: every message about the curve names both.
ballast::SieveCurve readCurve(const tool::Context& ctx, const std::string& curveFile) {
    if (curveFile == "specialGradeMidline") return ballast::specialGradeMidline();
    const std::string key = "system/generateGradationDict: 'curve.file' = '" + curveFile + "'";
    const std::filesystem::path file = ctx.caseDirectory().root() / curveFile;
    if (!std::filesystem::is_regular_file(file))
        throw InputError(key + ": no such file (" + file.string() +
                         "); give specialGradeMidline or a CSV file relative to the case, e.g. constant/gradation.csv");
    try {
        return ballast::readSieveCurve(file);
    } catch (const InputError& e) {
        throw InputError(key + ": " + e.what());
    }
}

void generate(tool::Context& ctx) {
    const auto& dict = ctx.dictionary("system/generateGradationDict");
    const ballast::MaterialSet materials = apps::readMaterials(ctx.dictionary("constant/materials"));
    const geometry::BedSection section(apps::readBedSection(ctx.dictionary("constant/bedSection")), "constant/bedSection");
    const ballast::SieveCurve curve = readCurve(ctx, dict.text("curve.file"));
    ballast::ClusterRule rule;
    rule.minSpheres = static_cast<int>(dict.integer("clusters.minSpheres"));
    rule.maxSpheres = static_cast<int>(dict.integer("clusters.maxSpheres"));
    rule.smallestSize = dict.real("clusters.smallestSize");
    rule.sizeScale = dict.real("clusters.sizeScale");
    if (rule.maxSpheres < rule.minSpheres)
        throw InputError("system/generateGradationDict", "clusters.maxSpheres", std::to_string(rule.maxSpheres),
                         "[clusters.minSpheres = " + std::to_string(rule.minSpheres) + ", 1000]");
    if (!(rule.smallestSize < curve.size.front()))
        throw InputError("system/generateGradationDict", "clusters.smallestSize", formatNumber(rule.smallestSize),
                         "(0, " + formatNumber(curve.size.front()) + "): below the first sieve");

    const double volume = dict.choice<bool>("amount.basis", {{"solidVolume", true}, {"bedSection", false}})
                              ? dict.real("amount.solidVolume")
                              // a model cut by mirror planes (section.symmetry, section.ends) is packed on
                              // its share of the width and length
                              : section.widthShare() * 2.0 * section.halfWidthAtFormation() * section.size().thickness *
                                    (section.modelEnd() - section.modelStart()) * (1 - dict.real("amount.porosity")) *
                                    dict.real("amount.overfill");
    Log::instance().line("drawing " + formatNumber(volume) + " m^3 of solid ballast (" +
                         formatNumber(volume * materials.ballast.density) + " kg)");
    Random rng(static_cast<std::uint64_t>(ctx.control().integer("run.seed")));
    const auto particles =
        ballast::generateClusters(curve, rule, materials.ballast.density, volume * materials.ballast.density, rng);

    std::size_t spheres = 0;
    std::vector<double> sieveSizes;
    for (const auto& p : particles) {
        spheres += p.centres.size();
        sieveSizes.push_back(p.sieveSize);
    }
    Log::instance().line("made " + std::to_string(particles.size()) + " particles with " + std::to_string(spheres) +
                         " spheres");

    caseio::StageWriter stage(ctx.caseDirectory(), "generateGradation", ctx.overwrite());
    caseio::StateExtras extras;
    extras.numbers["sieveSize"] = sieveSizes;
    extras.rng = rng.state();
    caseio::writeState(stage.folder(), ballast::templatesToState(particles, materials), extras);
    writeGradationReport(stage.reports(), curve, rule.sizeScale, particles, materials.ballast.density);
    ctx.stageInfo().set("particles", std::to_string(particles.size()));
    ctx.stageInfo().set("spheres", std::to_string(spheres));
    ctx.stageInfo().set("solidVolume", formatNumber(volume));
    ctx.stageInfo().set("end", tool::timestamp());
    stage.commit(ctx.stageInfo());
}

} // namespace

int main(int argc, char** argv) {
    const tool::ToolSpec spec{"generateGradation",
                              "draw ballast particles from a sieve curve and build them as sphere clusters",
                              "",
                              "generateGradation",
                              {&generateGradationDict(), &apps::materialsSchema(), &apps::bedSectionSchema()},
                              false};
    return tool::run(argc, argv, spec, generate);
}
