#include "CyclicReports.h"

#include "bdem/base/Log.h"
#include "bdem/caseio/CaseDirectory.h"
#include "bdem/caseio/Plot.h"
#include "bdem/caseio/StateFile.h"

#include <algorithm>
#include <cstdio>
#include <limits>

namespace bdem::apps {

namespace fs = std::filesystem;

namespace {

caseio::CsvTable table(const std::vector<ballast::NamedColumn>& columns, const std::vector<std::vector<double>>& rows) {
    std::vector<caseio::Column> header;
    for (const auto& c : columns) header.push_back({c.name, c.unit});
    caseio::CsvTable t(header);
    for (const auto& r : rows) t.addRow(r);
    return t;
}

caseio::PlotSeries series(const std::string& title, const std::vector<std::vector<double>>& rows, int x, int y,
                          double xScale = 1, double yScale = 1, const std::string& style = "lines") {
    caseio::PlotSeries s(title, style);
    for (const auto& r : rows) {
        s.x.push_back(xScale * r[static_cast<std::size_t>(x)]);
        s.y.push_back(yScale * r[static_cast<std::size_t>(y)]);
    }
    return s;
}

} // namespace

void writeCyclicReports(const fs::path& folder, const ballast::CyclicRecord& record,
                        const std::vector<std::vector<double>>& creepCycles, const ballast::CyclicSettings& settings,
                        const core::State& final, double wallPerCycle) {
    table(ballast::cyclicSampleColumns(), record.samples).write(folder / "samples.csv");
    const bool creep = creepCycles.size() == record.cycles.size() && !creepCycles.empty();
    if (!creep) {
        table(ballast::cyclicCycleColumns(), record.cycles).write(folder / "cycles.csv");
    } else {
        std::vector<ballast::NamedColumn> columns = ballast::cyclicCycleColumns();
        columns.push_back({"creep settlement", "m"});
        columns.push_back({"net settlement", "m"});
        columns.push_back({"creep broken total", "-"});
        std::vector<std::vector<double>> rows = record.cycles;
        for (std::size_t c = 0; c < rows.size(); ++c) {
            rows[c].push_back(creepCycles[c][2]);
            rows[c].push_back(record.cycles[c][2] - creepCycles[c][2]);
            rows[c].push_back(creepCycles[c][8]);
        }
        table(columns, rows).write(folder / "cycles.csv");
    }
    if (!record.monitors.empty()) table(ballast::cyclicMonitorColumns(), record.monitors).write(folder / "monitors.csv");

    const auto& last = record.cycles.back();
    // without a baseline the creep columns are NaN: "not measured", never a zero creep
    const double nan = std::numeric_limits<double>::quiet_NaN();
    const double creepSettlement = creep ? creepCycles.back()[2] : nan;
    caseio::CsvTable summary({{"cycles", "-"}, {"settlement", "m"}, {"broken in tension", "-"}, {"broken in shear", "-"},
                              {"broken total", "-"}, {"spheres", "-"}, {"wall time per cycle", "s"},
                              {"creep settlement", "m"}, {"net settlement", "m"}, {"creep broken total", "-"}});
    summary.addRow({static_cast<double>(settings.cycles), last[2], last[6], last[7], last[8],
                    static_cast<double>(final.radius.size()), wallPerCycle, creepSettlement, last[2] - creepSettlement,
                    creep ? creepCycles.back()[8] : nan});
    summary.write(folder / "summary.csv");

    // the reference study's figures 8, 9 and 11, and the load with the sleeper's response
    caseio::PlotSpec settlement{"Sleeper settlement at the unloaded point of each cycle", "cycle", "settlement [mm]", false,
                                {series("settlement", record.cycles, 0, 2, 1, 1e3, "linespoints")}};
    if (creep) {
        settlement.series.push_back(series("creep (no load)", creepCycles, 0, 2, 1, 1e3, "linespoints"));
        caseio::PlotSeries net("net of creep", "linespoints");
        for (std::size_t c = 0; c < record.cycles.size(); ++c) {
            net.x.push_back(record.cycles[c][0]);
            net.y.push_back(1e3 * (record.cycles[c][2] - creepCycles[c][2]));
        }
        settlement.series.push_back(net);
    }
    caseio::plotPng(folder / "settlement.png", settlement);
    caseio::plotPng(folder / "contactForce.png",
                    {"Mean ballast-ballast contact force", "cycle", "mean contact force [N]", false,
                     {series("mean", record.samples, 1, 9)}});
    caseio::plotPng(folder / "brokenBonds.png",
                    {"Broken bonds since loading began", "cycle", "broken bonds", false,
                     {series("total", record.cycles, 0, 8, 1, 1, "linespoints"),
                      series("tension", record.cycles, 0, 6, 1, 1, "linespoints"),
                      series("shear", record.cycles, 0, 7, 1, 1, "linespoints")}});
    caseio::plotPng(folder / "loadAndDisplacement.png",
                    {"Total fastener load (kN) and sleeper vertical displacement (mm)", "time [s]", "kN, mm", false,
                     {series("total load [kN]", record.samples, 0, 3, 1, 1e-3),
                      series("sleeper displacement [mm]", record.samples, 0, 4, 1, 1e3)}});
    if (!record.monitors.empty()) {
        caseio::PlotSpec spec{"Vertical acceleration of the monitor particles", "time [s]", "acceleration z [m/s^2]", false, {}};
        for (std::size_t m = 0; m < record.monitorGroups.size(); ++m) {
            std::vector<std::vector<double>> rows;
            for (const auto& r : record.monitors)
                if (static_cast<std::size_t>(r[1]) == m + 1) rows.push_back(r);
            spec.series.push_back(series("monitor " + std::to_string(m + 1), rows, 0, 8));
        }
        caseio::plotPng(folder / "monitors.png", spec);
    }
    char line[320];
    std::snprintf(line, sizeof line,
                  "\nafter %d cycles: settlement %.4g mm, broken bonds %g in tension and %g in shear; %.3g s wall time per cycle",
                  settings.cycles, 1e3 * last[2], last[6], last[7], wallPerCycle);
    Log::instance().line(line);
    if (creep) {
        std::snprintf(line, sizeof line, "net of the creep baseline: settlement %.4g mm (creep %.4g mm, %g bonds broken without load)",
                      1e3 * (last[2] - creepSettlement), 1e3 * creepSettlement, creepCycles.back()[8]);
        Log::instance().line(line);
    }
}

void linkSnapshots(const fs::path& snapshots, const fs::path& stage, const ballast::CyclicRecord& record) {
    std::vector<std::pair<int, std::string>> found;
    for (const auto& entry : fs::directory_iterator(snapshots)) {
        const std::string name = entry.path().filename().string();
        int cycle = -1;
        char tail = 0;
        if (std::sscanf(name.c_str(), "cycle_%d%c", &cycle, &tail) == 1 && cycle >= 0 && cycle <= record.cyclesDone)
            found.emplace_back(cycle, name);
        else
            fs::remove_all(entry.path()); // a snapshot a killed run left half written
    }
    std::sort(found.begin(), found.end());
    // Hard links, not a move: until the stage is committed the work folder must stay whole, so that a
    // kill between here and the commit loses nothing and -resume finds every snapshot where it was.
    for (const auto& [cycle, name] : found) {
        const fs::path target = stage / "snapshots" / name;
        fs::create_directories(target);
        for (const auto& file : fs::directory_iterator(snapshots / name)) {
            std::error_code linkFailed;
            fs::create_hard_link(file.path(), target / file.path().filename(), linkFailed);
            if (linkFailed) fs::copy_file(file.path(), target / file.path().filename()); // another file system
        }
    }
    std::vector<std::pair<double, std::string>> entries;
    for (const auto& [cycle, name] : found) {
        const double time = cycle == 0 ? record.startTime : record.cycles[static_cast<std::size_t>(cycle - 1)][1];
        entries.emplace_back(time, "snapshots/" + name + "/state.vtm");
    }
    caseio::writeSeries(stage / "snapshots.pvd", entries);
}

} // namespace bdem::apps
