#pragma once
// The ballast bed cross-section of the design code, in the x-z plane (x along the sleeper, z up; the
// formation at z = 0), extruded along the track (y in [0, modelLength]).
//
// Reading of the code dimensions (documented in doc/case.md):
//   * the sleeper base sits at z = thickness;
//   * the crib surface, flush with the sleeper top at its centre, is z_c = thickness + cribHeight;
//   * the top width is measured at the crib level: the side slopes (run:rise = slope) pass through
//     (+-topWidth/2, z_c) and reach the formation at +-(topWidth/2 + slope z_c);
//   * the shoulder heap rises shoulderHeap above z_c from the sleeper end (|x| = shoulderStart) and
//     meets the side slope, so its outer face continues the slope.
// The base section is the part below the sleeper base (what packBed compacts); the full section adds
// cribs and shoulders (what placeSleeper fills).

#include "bdem/geometry/Polygon.h"

namespace bdem::geometry {

struct BedSectionSize {
    double topWidth = 3.6;      ///< [m]
    double thickness = 0.35;    ///< under the sleeper [m]
    double slope = 1.75;        ///< horizontal run per unit rise [-]
    double shoulderHeap = 0.15; ///< [m]
    double cribHeight = 0.185;  ///< crib surface above the sleeper base (sleeper height at centre) [m]
    double shoulderStart = 1.3; ///< |x| where the heap begins (sleeper half length) [m]
    double modelLength = 0.6;   ///< along the track [m]
    /// The ends of the model along the track (the sleeper lies across it at y = modelLength / 2):
    ///  - Walls: walls at y = 0 and modelLength, one bay boxed in;
    ///  - Periodic: the bay repeats every modelLength (a track with a sleeper every modelLength);
    ///  - Mirror: the same track, modelled by its half bay y in [modelLength / 2, modelLength] between two
    ///    mirror planes, the sleeper's mid-plane and mid-crib (the sleeper and the loads are symmetric
    ///    about both), at half the cost.
    enum class Ends { Walls, Periodic, Mirror };
    Ends ends = Ends::Walls;
    /// true: only the half x >= 0 is modelled, with a mirror plane at the track centreline x = 0 (the
    /// support cases and the cyclic load are symmetric about it); false: the whole section.
    bool mirrorCentreline = false;
};

class BedSection {
public:
    /// Throws InputError (naming `where`) when the dimensions do not make a section.
    BedSection(const BedSectionSize& size, const std::string& where);

    const BedSectionSize& size() const { return size_; }
    const Polygon& base() const { return base_; }
    const Polygon& full() const { return full_; }
    /// Half width at the formation (z = 0).
    double halfWidthAtFormation() const;
    /// Half width of the base section's top (z = thickness).
    double halfWidthAtSleeperBase() const;
    double cribLevel() const { return size_.thickness + size_.cribHeight; }
    /// The extent along the track that the model holds: [0, modelLength], or the half bay
    /// [modelLength / 2, modelLength] with mirror ends.
    double modelStart() const { return size_.ends == BedSectionSize::Ends::Mirror ? 0.5 * size_.modelLength : 0.0; }
    double modelEnd() const { return size_.modelLength; }
    /// The share of the whole cross-section's width that the model holds (1, or 1/2 with the centreline
    /// a mirror plane).
    double widthShare() const { return size_.mirrorCentreline ? 0.5 : 1.0; }

private:
    BedSectionSize size_;
    Polygon base_, full_;
};

} // namespace bdem::geometry
