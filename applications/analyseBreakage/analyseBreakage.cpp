// analyseBreakage: the bonds broken in a runCyclic stage by mode, cycle and zone, as the reference study's
// Table 2 and Fig. 11, a point layer of the breaks for ParaView, and the same for other cases beside it.
#include "bdem/ballast/Breakage.h"
#include "bdem/ballast/LoadTests.h"
#include "bdem/ballast/Sleeper.h"
#include "bdem/base/Error.h"
#include "bdem/base/Log.h"
#include "bdem/caseio/Plot.h"
#include "bdem/caseio/StateFile.h"
#include "bdem/tool/Tool.h"

#include <algorithm>
#include <optional>
#include <map>
#include <limits>
#include <array>
#include <cstdio>
#include <sstream>

using namespace bdem;
namespace fs = std::filesystem;

namespace {

const config::Schema& analyseBreakageDict() {
    static const config::Schema schema = [] {
        using namespace config;
        Schema s("system/analyseBreakageDict", "broken bonds by mode, cycle and zone; comparison of cases");
        s.real("zones.railSeatHalfLength", 0.2, positive(),
               "a break under the sleeper within this distance along it of a rail seat is under that rail seat [m]")
            .real("zones.depth", 0.15, positive(), "breaks deeper than this below the sleeper base are in the deep bed [m]")
            .text("compare.cases", "",
                  "other case directories (relative to this case, space separated) whose runCyclic stages are "
                  "analysed beside this one [-]");
        return s;
    }();
    return schema;
}

struct CaseBreakage {
    std::string name;
    ballast::BreakageCounts counts;
    std::optional<ballast::ZoneEdge> zoneEdge; ///< with a breakage zone
    double particleSize = 0;                   ///< the band of zoneEdge [m]
};

/// The mean size of the ballast particles (each cluster's largest extent through its mass centre), and
/// the box of their sphere centres (the bed's extent).
struct BallastExtent {
    double meanSize = 0;
    core::Vec3 lower = core::Vec3::Constant(std::numeric_limits<double>::infinity());
    core::Vec3 upper = -core::Vec3::Constant(std::numeric_limits<double>::infinity());
};

BallastExtent ballastExtent(const core::State& state, int sleeperClump) {
    BallastExtent e;
    std::map<int, std::pair<core::Vec3, double>> centres;
    for (std::size_t k = 0; k < state.radius.size(); ++k) {
        if (state.group[k] < 0 || state.clump[k] == sleeperClump) continue;
        const core::Vec3 x = state.settings.wrapped(state.position[k]);
        e.lower = e.lower.cwiseMin(x);
        e.upper = e.upper.cwiseMax(x);
        auto& [sum, mass] = centres[state.group[k]];
        if (mass == 0) sum.setZero();
        sum += state.mass[k] * state.position[k];
        mass += state.mass[k];
    }
    std::map<int, double> reach;
    for (std::size_t k = 0; k < state.radius.size(); ++k) {
        const auto c = centres.find(state.group[k]);
        if (c == centres.end() || state.clump[k] == sleeperClump) continue;
        const double r = (state.position[k] - c->second.first / c->second.second).norm() + state.radius[k];
        reach[state.group[k]] = std::max(reach[state.group[k]], r);
    }
    for (const auto& [group, r] : reach) e.meanSize += 2.0 * r / double(reach.size());
    return e;
}

CaseBreakage analyseCase(const fs::path& caseRoot, const std::string& name, const config::Dictionary& d) {
    const caseio::CaseDirectory dir(caseRoot);
    dir.requireStage("runCyclic", "analyseBreakage (case " + caseRoot.string() + ")");
    caseio::StateExtras extras;
    const core::State state = caseio::readState(dir.stage("runCyclic"), &extras);
    const std::string where = (caseRoot / "stages/runCyclic").string();
    const ballast::SleeperRecord sleeper = ballast::loadSleeper(extras.numbers, where);
    const ballast::CyclicRecord record = ballast::CyclicRecord::load(extras.numbers, where);
    const auto settings = extras.numbers.find("cyclicSettings");
    if (settings == extras.numbers.end() || settings->second.size() != 2)
        throw InputError(where + ": 'cyclicSettings' is missing; the stage was not written by runCyclic");

    ballast::ZoneLayout layout;
    const geometry::Solid solid = sleeper.solidAt(record.startCentroid, record.startOrientation);
    layout.sleeperStart = solid.lower().x();
    layout.sleeperEnd = solid.upper().x();
    layout.baseLevel = solid.lower().z();
    std::vector<double> seats;
    for (const core::Vec3& f : sleeper.fasteners) seats.push_back(sleeper.current(f, record.startCentroid, record.startOrientation).x());
    std::sort(seats.begin(), seats.end());
    const std::size_t half = seats.size() / 2;
    for (std::size_t k = 0; k < seats.size(); ++k) (k < half ? layout.railSeatLeft : layout.railSeatRight) += seats[k] / double(std::max<std::size_t>(half, 1));
    layout.railSeatHalfLength = d.real("zones.railSeatHalfLength");
    layout.depth = d.real("zones.depth");
    if (const auto voids = extras.numbers.find("voidBounds"); voids != extras.numbers.end())
        for (std::size_t k = 0; k + 5 < voids->second.size(); k += 6) layout.voids.emplace_back(voids->second[k], voids->second[k + 3]);
    CaseBreakage result{name, ballast::countBreaks(state.breaks, record.startTime, settings->second[0],
                                                   static_cast<int>(settings->second[1]), layout), std::nullopt, 0.0};
    if (const auto zone = extras.numbers.find("breakageZone"); zone != extras.numbers.end() && zone->second.size() == 6) {
        const core::Vec3 lower(zone->second[0], zone->second[1], zone->second[2]);
        const core::Vec3 upper(zone->second[3], zone->second[4], zone->second[5]);
        const BallastExtent bed = ballastExtent(state, sleeper.clump);
        // a face bounds breakage where there is bed beyond it; the top (the sleeper's top) never does
        std::array<bool, 6> inBed{};
        for (int a = 0; a < 3; ++a) {
            inBed[static_cast<std::size_t>(2 * a)] = lower[a] > bed.lower[a];
            inBed[static_cast<std::size_t>(2 * a + 1)] = a < 2 && upper[a] < bed.upper[a];
        }
        if (state.settings.periodic()) {
            const int a = state.settings.periodicAxis;
            const bool shorter = upper[a] - lower[a] < state.settings.periodicLength;
            inBed[static_cast<std::size_t>(2 * a)] = inBed[static_cast<std::size_t>(2 * a + 1)] = shorter;
        }
        result.particleSize = bed.meanSize;
        result.zoneEdge = ballast::zoneEdge(result.counts.points, lower, upper, bed.meanSize, inBed);
    }
    return result;
}

void writePointLayer(const fs::path& file, const ballast::BreakageCounts& counts) {
    caseio::PointSet points;
    auto& mode = points.scalars["mode"];
    auto& time = points.scalars["time"];
    auto& cycle = points.scalars["cycle"];
    auto& zone = points.scalars["zone"];
    for (const auto& p : counts.points) {
        points.position.push_back(p.position);
        points.radius.push_back(0.0);
        mode.push_back(p.mode);
        time.push_back(p.time);
        cycle.push_back(p.cycle);
        zone.push_back(static_cast<double>(static_cast<int>(p.zone)));
    }
    caseio::writePoints(file, points);
}

void writeTables(const fs::path& out, const std::vector<CaseBreakage>& cases) {
    // Table 2 of the reference study: modes down, cases across
    std::vector<caseio::Column> columns{{"mode (1 tension 2 shear 3 total)", "-"}};
    for (const auto& c : cases) columns.push_back({c.name, "-"});
    caseio::CsvTable table2(columns);
    for (int mode = 0; mode < 3; ++mode) {
        std::vector<double> row{double(mode + 1)};
        for (const auto& c : cases) row.push_back(mode == 0 ? c.counts.tension : mode == 1 ? c.counts.shear : c.counts.tension + c.counts.shear);
        table2.addRow(row);
    }
    table2.write(out / "table2.csv");

    const auto& own = cases.front().counts;
    std::vector<caseio::Column> zoneColumns{{"mode (1 tension 2 shear 3 total)", "-"}};
    for (int z = 0; z < ballast::kBreakZones; ++z) zoneColumns.push_back({ballast::zoneName(static_cast<ballast::BreakZone>(z)), "-"});
    caseio::CsvTable zones(zoneColumns);
    for (int mode = 0; mode < 3; ++mode) {
        std::vector<double> row{double(mode + 1)};
        for (const auto& z : own.perZone) row.push_back(mode < 2 ? z[mode] : z[0] + z[1]);
        zones.addRow(row);
    }
    zones.write(out / "zones.csv");

    caseio::CsvTable perCycle({{"cycle", "-"}, {"tension", "-"}, {"shear", "-"}, {"total", "-"}, {"cumulative tension", "-"},
                               {"cumulative shear", "-"}, {"cumulative total", "-"}});
    int t = 0, s = 0;
    for (std::size_t k = 0; k < own.perCycle.size(); ++k) {
        t += own.perCycle[k][0];
        s += own.perCycle[k][1];
        perCycle.addRow({double(k + 1), double(own.perCycle[k][0]), double(own.perCycle[k][1]),
                         double(own.perCycle[k][0] + own.perCycle[k][1]), double(t), double(s), double(t + s)});
    }
    perCycle.write(out / "perCycle.csv");
}

void writePlots(const fs::path& out, const std::vector<CaseBreakage>& cases) {
    // Fig. 11 of the reference study: cumulative broken bonds against cycles, (a) total (b) tension (c) shear
    const char* names[3] = {"Total", "Tension", "Shear"};
    for (int panel = 0; panel < 3; ++panel) {
        caseio::PlotSpec spec{std::string("Cumulative broken bonds: ") + (panel == 0 ? "total" : panel == 1 ? "tension" : "shear"),
                              "cycle", "broken bonds", false, {}};
        for (const auto& c : cases) {
            caseio::PlotSeries series(c.name, "linespoints");
            double sum = 0;
            series.x.push_back(0);
            series.y.push_back(0);
            for (std::size_t k = 0; k < c.counts.perCycle.size(); ++k) {
                const auto& n = c.counts.perCycle[k];
                sum += panel == 0 ? n[0] + n[1] : n[static_cast<std::size_t>(panel - 1)];
                series.x.push_back(double(k + 1));
                series.y.push_back(sum);
            }
            spec.series.push_back(series);
        }
        caseio::plotPng(out / (std::string("broken") + names[panel] + ".png"), spec);
    }
}

void logTable(const std::vector<CaseBreakage>& cases) {
    std::ostringstream text;
    char cell[64];
    text << "\nbroken bonds after the cycles (Table 2 form)\n" << "                   ";
    for (const auto& c : cases) {
        std::snprintf(cell, sizeof cell, "%16s", c.name.c_str());
        text << cell;
    }
    const char* rows[3] = {"tension", "shear", "total"};
    for (int mode = 0; mode < 3; ++mode) {
        std::snprintf(cell, sizeof cell, "\n%-19s", rows[mode]);
        text << cell;
        for (const auto& c : cases) {
            std::snprintf(cell, sizeof cell, "%16d", mode == 0 ? c.counts.tension : mode == 1 ? c.counts.shear : c.counts.tension + c.counts.shear);
            text << cell;
        }
    }
    text << "\n\nby zone (" << cases.front().name << "): ";
    for (int z = 0; z < ballast::kBreakZones; ++z) {
        const auto& n = cases.front().counts.perZone[static_cast<std::size_t>(z)];
        text << ballast::zoneName(static_cast<ballast::BreakZone>(z)) << " " << n[0] << "T/" << n[1] << "S  ";
    }
    Log::instance().line(text.str());
}

void analyse(tool::Context& ctx) {
    const config::Dictionary& d = ctx.dictionary("system/analyseBreakageDict");
    const fs::path root = ctx.caseDirectory().root();
    std::vector<CaseBreakage> cases{analyseCase(root, fs::weakly_canonical(fs::absolute(root)).filename().string(), d)};
    if (cases.front().name.empty() || cases.front().name == ".") cases.front().name = "this case";
    std::istringstream others(d.text("compare.cases"));
    std::string other;
    while (others >> other) {
        const fs::path dir = root / other;
        if (!fs::is_directory(dir))
            throw InputError("system/analyseBreakageDict", "compare.cases", other, "case directories relative to " + root.string());
        cases.push_back(analyseCase(dir, fs::path(other).lexically_normal().filename().string(), d));
    }
    caseio::StageWriter stage(ctx.caseDirectory(), "analyseBreakage", ctx.overwrite());
    writePointLayer(stage.folder() / "breaks.vtp", cases.front().counts);
    writeTables(stage.reports(), cases);
    writePlots(stage.reports(), cases);
    logTable(cases);
    const CaseBreakage& own = cases.front();
    auto& info = ctx.stageInfo();
    if (own.zoneEdge) {
        const ballast::ZoneEdge& e = *own.zoneEdge;
        char line[400];
        std::snprintf(line, sizeof line,
                      "breakage zone: %d breaks inside it, %d of them within one particle size (%.3g m) of its boundary in "
                      "the bed; breaks per volume there %.3g times the zone's core",
                      e.inside, e.nearBoundary, own.particleSize, e.densityRatio());
        Log::instance().line(line);
        if (e.suggestsTooSmall())
            Log::instance().line("Warning: the breaks do not thin out toward the breakage zone's boundary, so breakage "
                                 "probably goes on outside it: the zone is too small for this case. Enlarge "
                                 "breakage.zoneMargin or breakage.zoneDepth in system/runCyclicDict, or use breakage.zone = everywhere");
        info.set("zoneBreaks", std::to_string(e.inside));
        info.set("zoneBreaksNearBoundary", std::to_string(e.nearBoundary));
        info.set("zoneBoundaryDensityRatio", formatNumber(e.densityRatio()));
        info.set("zoneTooSmall", e.suggestsTooSmall() ? "yes" : "no");
    }
    info.set("brokenInTension", std::to_string(cases.front().counts.tension));
    info.set("brokenInShear", std::to_string(cases.front().counts.shear));
    info.set("casesCompared", std::to_string(cases.size()));
    info.set("end", tool::timestamp());
    stage.commit(info);
}

} // namespace

int main(int argc, char** argv) {
    const tool::ToolSpec spec{"analyseBreakage",
                              "broken bonds of runCyclic stages by mode, cycle and zone; comparison of cases",
                              "runCyclic",
                              "analyseBreakage",
                              {&analyseBreakageDict()},
                              false};
    return tool::run(argc, argv, spec, analyse);
}
