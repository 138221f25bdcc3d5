#pragma once
// Dictionaries that several tools read: constant/materials, constant/bedSection and constant/sleeper.

#include "bdem/ballast/Materials.h"
#include "bdem/ballast/SleeperPlacement.h"
#include "bdem/config/Dictionary.h"
#include "bdem/geometry/BedSection.h"
#include "bdem/geometry/Solid.h"

#include <filesystem>
#include <utility>
#include <vector>

namespace bdem::apps {

const config::Schema& materialsSchema();
const config::Schema& bedSectionSchema();
/// packBed reads it too, to refuse a bay too short for the sleeper before hours of packing.
const config::Schema& sleeperSchema();

ballast::MaterialSet readMaterials(const config::Dictionary& dict);
geometry::BedSectionSize readBedSection(const config::Dictionary& dict);
/// The sleeper solid in its own frame (base at z = 0, centred) and its fastener points; a mesh file is
/// found relative to `caseRoot`.
std::pair<geometry::Solid, std::vector<core::Vec3>> readSleeper(const config::Dictionary& dict,
                                                                const std::filesystem::path& caseRoot);

/// The relaxation keys of the sleeper tools (run.*, relax.* but relax.sleeper, report.supportBin).
void addRelaxationKeys(config::Schema& schema);

/// The creep criterion of a relaxation (relax.creepSpeed, relax.creepWindow, relax.creepRatio), the one
/// declaration that packBed and the sleeper tools share; `defaults` gives the tool's own defaults.
struct CreepKeys {
    double speed = 0, window = 0.05, ratio = 0.05;
};
void addCreepKeys(config::Schema& schema, const CreepKeys& defaults);
CreepKeys readCreep(const config::Dictionary& dict);
ballast::RelaxSettings readRelaxation(const config::Dictionary& dict, int threads, double progressInterval);

} // namespace bdem::apps
