#pragma once
// What runCyclic writes besides its state: the time series, the per-cycle table, monitors, plots, and the
// snapshot series.
#include "bdem/ballast/LoadTests.h"

#include <filesystem>

namespace bdem::apps {

/// `creepCycles`: the creep baseline's per-cycle table (empty when none ran); with it cycles.csv and
/// summary.csv also give the creep settlement and the settlement net of it.
void writeCyclicReports(const std::filesystem::path& folder, const ballast::CyclicRecord& record,
                        const std::vector<std::vector<double>>& creepCycles, const ballast::CyclicSettings& settings,
                        const core::State& final, double wallPerCycle);

/// Hard-link the snapshot states into the stage (the work folder stays whole until the commit) and index
/// them in snapshots.pvd (times from the record).
void linkSnapshots(const std::filesystem::path& snapshots, const std::filesystem::path& stage,
                   const ballast::CyclicRecord& record);

} // namespace bdem::apps
