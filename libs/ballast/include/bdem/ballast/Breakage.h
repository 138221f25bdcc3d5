#pragma once
// Where and when bonds broke in a cyclic run: by mode, by cycle and by zone of the bed around the sleeper.
//
// Zones (x along the sleeper, z up; the sleeper base level and ends as the cyclic run began):
//   crib           above the base level, between the sleeper ends
//   shoulder       beyond the sleeper ends, down to the deep zone
//   deep           more than `depth` below the base level
//   railSeatLeft/Right  under the sleeper within `railSeatHalfLength` of a rail seat (fastener pair centre)
//   underVoids     under the sleeper within the x range of a void region
//   underSleeper   under the sleeper elsewhere
// A break takes the first zone of this order that claims it: crib, shoulder (above), deep, shoulder,
// underVoids, railSeatLeft, railSeatRight, underSleeper. The position across the track (y) is not used:
// the model is one sleeper spacing long.

#include "bdem/core/Simulation.h"

#include <array>
#include <string>
#include <vector>

namespace bdem::ballast {

enum class BreakZone { RailSeatLeft = 0, RailSeatRight, UnderVoids, UnderSleeper, Crib, Shoulder, Deep };
constexpr int kBreakZones = 7;
const char* zoneName(BreakZone zone);

struct ZoneLayout {
    double sleeperStart = 0, sleeperEnd = 0; ///< x of the sleeper ends [m]
    double baseLevel = 0;                   ///< [m]
    double railSeatLeft = 0, railSeatRight = 0; ///< x of the rail seats [m]
    double railSeatHalfLength = 0.2;        ///< [m]
    double depth = 0.15;                    ///< below the base level, still "under the sleeper" [m]
    std::vector<std::pair<double, double>> voids; ///< x ranges of the void regions [m]
};
BreakZone classifyBreak(const core::Vec3& position, const ZoneLayout& layout);

/// Counts of a run's breaks after its loading began.
struct BreakageCounts {
    double startTime = 0, frequency = 20;
    int cycles = 0;
    std::vector<std::array<int, 2>> perCycle;              ///< [cycle - 1][tension, shear]
    std::array<std::array<int, 2>, kBreakZones> perZone{}; ///< [zone][tension, shear]
    int tension = 0, shear = 0;
    struct Point {
        core::Vec3 position;
        int mode = 1; ///< 1 tension, 2 shear (as the bonds' state)
        double time = 0;
        int cycle = 0; ///< 1-based cycle it broke in
        BreakZone zone = BreakZone::UnderSleeper;
    };
    std::vector<Point> points;
};

/// Breaks at or after startTime are counted; the cycle of a break is floor((time - start) f) + 1, clamped
/// to [1, cycles].
BreakageCounts countBreaks(const std::vector<core::BondBreak>& breaks, double startTime, double frequency, int cycles,
                           const ZoneLayout& layout);

/// How a run's breaks lie against the boundary of its breakage zone (runCyclic's breakage.zone): the
/// breaks inside the box [lower, upper], those within `band` (a particle size) of one of its faces that
/// lies inside the bed (`inBed[f]` for faces -x, +x, -y, +y, -z, +z; a face beyond the bed bounds no
/// breakage), and the breaks per volume of the box in that band against those in the rest of it (the
/// bed's shape is not subtracted from either volume). Breakage that does not die out toward the
/// boundary (a density ratio near 1 or above) would have gone on outside it: the zone is too small.
struct ZoneEdge {
    int inside = 0, nearBoundary = 0;
    double bandVolume = 0, coreVolume = 0; ///< [m^3]
    /// Breaks per volume near the boundary over breaks per volume in the core; NaN without breaks in
    /// the core or an empty band.
    double densityRatio() const;
    /// The breaks do not thin out toward the boundary: at least `minimumBreaks` near it at a density of
    /// at least half the core's (or none in the core at all).
    bool suggestsTooSmall(int minimumBreaks = 5) const;
};
ZoneEdge zoneEdge(const std::vector<BreakageCounts::Point>& points, const core::Vec3& lower, const core::Vec3& upper,
                  double band, const std::array<bool, 6>& inBed);

} // namespace bdem::ballast
