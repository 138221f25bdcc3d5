#pragma once
// State files: the engine state as VTK XML PolyData (binary, Float64, zlib), one file per table, and an
// index (state.vtm) that opens them together in ParaView. The files are lossless: reading them gives
// back the exact State that was written.
//
//   spheres.vtp   spheres as points with radius, velocity, ... (Glyph by 'radius' shows them)
//   clumps.vtp    rigid bodies at their centroids with orientation and mass properties
//   bonds.vtp     contact bonds as lines (state 0 intact, 1 broken in tension, 2 in shear)
//   breaks.vtp    bond failures as points (mode, time, step, forces at failure)
//   contacts.vtp  candidate pairs as lines with shear history and force (touching = 1 when in contact)
//   walls.vtp     walls as polygons; their exact description is in the field data

#include "bdem/core/State.h"

#include <cstdint>
#include <filesystem>
#include <map>
#include <string>
#include <vector>

namespace bdem::caseio {

/// What a tool keeps beside the engine state: named numeric columns (e.g. per-cluster data) and the
/// state of its random generator.
struct StateExtras {
    std::map<std::string, std::vector<double>> numbers;
    std::vector<std::uint64_t> rng;
};

/// The layout version of the state files this build writes and reads (also in every stageInfo). 3: the
/// periodic axis and the step limit in the run table; 2: the declared tables, inline base64 arrays,
/// state.sums; 1: appended raw data, before the declaration.
int stateFormatVersion();

void writeState(const std::filesystem::path& folder, const core::State& state, const StateExtras& extras = {});
/// Throws InputError naming the file when it is missing, unreadable or inconsistent.
core::State readState(const std::filesystem::path& folder, StateExtras* extras = nullptr);

/// Open the stage's state.vtm index as ParaView does (vtkXMLMultiBlockDataReader) and return how many
/// of its blocks hold data; throws InputError when the index cannot be read.
unsigned stateIndexBlocks(const std::filesystem::path& folder);

/// Spheres as points with a radius and named point arrays (for outputs that are not a full state, such
/// as cluster templates). Scalars are one value per point, vectors three.
struct PointSet {
    std::vector<core::Vec3> position;
    std::vector<double> radius;
    std::map<std::string, std::vector<double>> scalars;
    std::map<std::string, std::vector<core::Vec3>> vectors;
    std::map<std::string, std::vector<double>> fieldNumbers; ///< whole-set arrays
};
void writePoints(const std::filesystem::path& file, const PointSet& points);
PointSet readPoints(const std::filesystem::path& file);

/// Closed polygons (e.g. void regions or a bed outline) with a cell scalar, for display.
void writePolygons(const std::filesystem::path& file, const std::vector<std::vector<core::Vec3>>& polygons,
                   const std::string& cellArrayName = {}, const std::vector<double>& cellValues = {});

/// A ParaView time series index (.pvd) listing (time, file) pairs; written atomically.
void writeSeries(const std::filesystem::path& pvd, const std::vector<std::pair<double, std::string>>& entries);

} // namespace bdem::caseio
