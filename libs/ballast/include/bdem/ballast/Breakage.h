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

} // namespace bdem::ballast
