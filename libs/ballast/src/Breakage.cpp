#include "bdem/ballast/Breakage.h"

#include <algorithm>
#include <cmath>

namespace bdem::ballast {

const char* zoneName(BreakZone zone) {
    static const char* names[kBreakZones] = {"railSeatLeft", "railSeatRight", "underVoids", "underSleeper",
                                             "crib",         "shoulder",      "deep"};
    return names[static_cast<int>(zone)];
}

BreakZone classifyBreak(const core::Vec3& p, const ZoneLayout& z) {
    const bool alongSleeper = p.x() >= z.sleeperStart && p.x() <= z.sleeperEnd;
    if (p.z() > z.baseLevel) return alongSleeper ? BreakZone::Crib : BreakZone::Shoulder;
    if (z.baseLevel - p.z() > z.depth) return BreakZone::Deep;
    if (!alongSleeper) return BreakZone::Shoulder;
    for (const auto& [x0, x1] : z.voids)
        if (p.x() >= x0 && p.x() <= x1) return BreakZone::UnderVoids;
    if (std::abs(p.x() - z.railSeatLeft) <= z.railSeatHalfLength) return BreakZone::RailSeatLeft;
    if (std::abs(p.x() - z.railSeatRight) <= z.railSeatHalfLength) return BreakZone::RailSeatRight;
    return BreakZone::UnderSleeper;
}

BreakageCounts countBreaks(const std::vector<core::BondBreak>& breaks, double startTime, double frequency, int cycles,
                           const ZoneLayout& layout) {
    BreakageCounts c;
    c.startTime = startTime;
    c.frequency = frequency;
    c.cycles = cycles;
    c.perCycle.assign(static_cast<std::size_t>(std::max(cycles, 0)), {0, 0});
    for (const core::BondBreak& b : breaks) {
        if (b.time < startTime) continue;
        const int mode = b.mode == core::BondState::BrokenShear ? 1 : 0;
        const int cycle = std::clamp(static_cast<int>(std::floor((b.time - startTime) * frequency)) + 1, 1, std::max(cycles, 1));
        const BreakZone zone = classifyBreak(b.position, layout);
        if (cycles > 0) ++c.perCycle[static_cast<std::size_t>(cycle - 1)][mode];
        ++c.perZone[static_cast<int>(zone)][mode];
        (mode == 0 ? c.tension : c.shear) += 1;
        c.points.push_back({b.position, mode + 1, b.time, cycle, zone});
    }
    return c;
}

} // namespace bdem::ballast
