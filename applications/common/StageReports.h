#pragma once
// Reports that several tools write: the phases of a relaxation, the base support along the sleeper, and
// solids (sleeper, voids) as polygons for ParaView.

#include "bdem/ballast/BedPacking.h"
#include "bdem/ballast/Sleeper.h"
#include "bdem/geometry/Solid.h"

#include <filesystem>
#include <vector>

namespace bdem::apps {

/// phases.csv and a table in the log.
void writePhases(const std::filesystem::path& folder, const std::vector<ballast::PhaseReport>& phases);

/// baseSupport.csv and baseSupport.png: base contacts and force along the sleeper.
void writeBaseSupport(const std::filesystem::path& folder, const ballast::BaseSupport& support, const std::string& title);

/// Closed solids as triangles in one .vtp, with a cell array `region` numbering them from 1.
void writeSolids(const std::filesystem::path& file, const std::vector<const geometry::Solid*>& solids);

} // namespace bdem::apps
