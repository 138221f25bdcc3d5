#pragma once
// Dictionaries that several tools read: constant/materials and constant/bedSection.

#include "bdem/ballast/Materials.h"
#include "bdem/config/Dictionary.h"
#include "bdem/geometry/BedSection.h"

namespace bdem::apps {

const config::Schema& materialsSchema();
const config::Schema& bedSectionSchema();

ballast::MaterialSet readMaterials(const config::Dictionary& dict);
geometry::BedSectionSize readBedSection(const config::Dictionary& dict);

} // namespace bdem::apps
