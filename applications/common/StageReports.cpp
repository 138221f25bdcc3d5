#include "StageReports.h"

#include "bdem/base/Log.h"
#include "bdem/caseio/CaseDirectory.h"
#include "bdem/caseio/Plot.h"
#include "bdem/caseio/StateFile.h"

#include <cstdio>

namespace bdem::apps {

void writePhases(const std::filesystem::path& folder, const std::vector<ballast::PhaseReport>& phases) {
    caseio::CsvTable table({{"phase", "-"}, {"steps", "-"}, {"simulated time", "s"}, {"wall time", "s"},
                            {"final ratio", "-"}, {"converged", "-"},
                            {"creep speed", "m/s"}, {"at rest by creep", "-"}});
    Log& log = Log::instance();
    log.line("\nphase      steps   simulated [s]   wall [s]   ratio");
    for (std::size_t k = 0; k < phases.size(); ++k) {
        const auto& p = phases[k];
        table.addRow({static_cast<double>(k), static_cast<double>(p.steps), p.simulatedTime, p.wallTime, p.finalRatio,
                      p.converged ? 1.0 : 0.0, p.creepSpeed, p.atRestByCreep ? 1.0 : 0.0});
        char line[128];
        std::snprintf(line, sizeof line, "%-8s %8lld %15.4g %10.1f %9.3g", p.name.c_str(), static_cast<long long>(p.steps),
                      p.simulatedTime, p.wallTime, p.finalRatio);
        log.line(line);
    }
    table.write(folder / "phases.csv");
}

void writeBaseSupport(const std::filesystem::path& folder, const ballast::BaseSupport& support, const std::string& title) {
    caseio::CsvTable table({{"x from", "m"}, {"x to", "m"}, {"base contacts", "-"}, {"vertical force", "N"}});
    caseio::PlotSeries force("ballast force on the sleeper base per bin", "linespoints");
    for (const ballast::SupportBin& b : support.bins) {
        table.addRow({b.x0, b.x1, static_cast<double>(b.contacts), b.verticalForce});
        force.x.push_back(0.5 * (b.x0 + b.x1));
        force.y.push_back(b.verticalForce);
    }
    table.write(folder / "baseSupport.csv");
    caseio::plotPng(folder / "baseSupport.png",
                    caseio::PlotSpec{title, "x along the sleeper [m]", "vertical force [N]", false, {force}});
    char text[200];
    std::snprintf(text, sizeof text, "base support: %.0f %% of %zu bins along the sleeper touched, %.3g m without contact",
                  100.0 * support.coverage, support.bins.size(), support.unsupportedLength);
    Log::instance().line(text);
}

void writeSolids(const std::filesystem::path& file, const std::vector<const geometry::Solid*>& solids) {
    std::vector<std::vector<core::Vec3>> polygons;
    std::vector<double> region;
    for (std::size_t k = 0; k < solids.size(); ++k)
        for (const auto& t : solids[k]->triangles()) {
            polygons.push_back({solids[k]->vertices()[t[0]], solids[k]->vertices()[t[1]], solids[k]->vertices()[t[2]]});
            region.push_back(static_cast<double>(k + 1));
        }
    caseio::writePolygons(file, polygons, "region", region);
}

} // namespace bdem::apps
