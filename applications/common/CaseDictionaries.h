#pragma once
// Dictionaries that several tools read: constant/materials and constant/bedSection.

#include "bdem/ballast/Materials.h"
#include "bdem/ballast/SleeperPlacement.h"
#include "bdem/config/Dictionary.h"
#include "bdem/geometry/BedSection.h"

namespace bdem::apps {

const config::Schema& materialsSchema();
const config::Schema& bedSectionSchema();

ballast::MaterialSet readMaterials(const config::Dictionary& dict);
geometry::BedSectionSize readBedSection(const config::Dictionary& dict);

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
