#include "bdem/ballast/Breakage.h"

#include <algorithm>
#include <cmath>
#include <limits>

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

double ZoneEdge::densityRatio() const {
    const int core = inside - nearBoundary;
    if (core <= 0 || bandVolume <= 0 || coreVolume <= 0) return std::numeric_limits<double>::quiet_NaN();
    return (nearBoundary / bandVolume) / (core / coreVolume);
}

bool ZoneEdge::suggestsTooSmall(int minimumBreaks) const {
    if (nearBoundary < minimumBreaks) return false;
    const double ratio = densityRatio();
    return std::isnan(ratio) || ratio >= 0.5;
}

ZoneEdge zoneEdge(const std::vector<BreakageCounts::Point>& points, const core::Vec3& lower, const core::Vec3& upper,
                  double band, const std::array<bool, 6>& inBed) {
    ZoneEdge e;
    // the core: the box shrunk by the band at each face that bounds breakage
    core::Vec3 coreLower = lower, coreUpper = upper;
    for (int a = 0; a < 3; ++a) {
        if (inBed[static_cast<std::size_t>(2 * a)]) coreLower[a] += band;
        if (inBed[static_cast<std::size_t>(2 * a + 1)]) coreUpper[a] -= band;
    }
    const core::Vec3 box = upper - lower, inner = (coreUpper - coreLower).cwiseMax(0.0);
    e.coreVolume = inner.prod();
    e.bandVolume = box.prod() - e.coreVolume;
    for (const auto& p : points) {
        const core::Vec3& x = p.position;
        if ((x.array() < lower.array()).any() || (x.array() > upper.array()).any()) continue;
        ++e.inside;
        if ((x.array() < coreLower.array()).any() || (x.array() > coreUpper.array()).any()) ++e.nearBoundary;
    }
    return e;
}

} // namespace bdem::ballast
