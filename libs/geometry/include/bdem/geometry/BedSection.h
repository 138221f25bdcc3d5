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
    /// The ends of the model along the track: false, walls at y = 0 and modelLength (one bay boxed in);
    /// true, periodic with period modelLength (a track with a sleeper every modelLength).
    bool periodicEnds = false;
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

private:
    BedSectionSize size_;
    Polygon base_, full_;
};

} // namespace bdem::geometry
