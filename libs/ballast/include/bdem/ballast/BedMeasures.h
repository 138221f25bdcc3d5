#pragma once
// What a packed bed is measured by: porosity, coordination number and surface profile.

#include "bdem/core/State.h"
#include "bdem/geometry/BedSection.h"

#include <vector>

namespace bdem::ballast {

struct BedMeasures {
    std::size_t clusters = 0, spheres = 0;
    double solidVolume = 0;        ///< [m^3] of every sphere
    double sectionPorosity = 0;    ///< 1 - solid volume of clusters with centroid inside / section volume
    double corePorosity = NAN;     ///< sampled in the interior away from walls and surface (NaN if none)
    std::size_t coreSamples = 0;
    double coordination = 0;       ///< mean number of other particles a particle touches
    double sphereCoordination = 0; ///< mean number of touching spheres of other particles per sphere
    double meanSieveSize = 0;      ///< mass-weighted mean particle size, for tolerances [m]
};

struct ProfilePoint {
    double x = 0;       ///< bin centre [m]
    double surface = NAN; ///< highest sphere top in the bin [m]
    double target = NAN;  ///< the section's surface at x [m]
};

/// `sieveSize` per group (cluster id) gives the particle sizes; groups index it. The model holds y in
/// [modelStart, modelEnd] of the section (and the half x >= 0 where a mirror plane lies at x = 0).
BedMeasures measureBed(const core::State& state, const geometry::Polygon& section, double modelStart, double modelEnd,
                       const std::vector<double>& sieveSizeOfGroup, std::uint64_t seed);

/// Surface height in bins of `binWidth` across the section, against the section's own surface.
std::vector<ProfilePoint> surfaceProfile(const core::State& state, const geometry::Polygon& section, double binWidth);

} // namespace bdem::ballast
