#include "bdem/geometry/BedSection.h"

#include "bdem/base/Error.h"

namespace bdem::geometry {

namespace {
Polygon basePolygon(const BedSectionSize& s, const std::string& where) {
    const double zc = s.thickness + s.cribHeight;
    const double bottom = 0.5 * s.topWidth + s.slope * zc;
    const double top = 0.5 * s.topWidth + s.slope * s.cribHeight;
    return Polygon({{-bottom, 0.0}, {bottom, 0.0}, {top, s.thickness}, {-top, s.thickness}}, where + " (base section)");
}

Polygon fullPolygon(const BedSectionSize& s, const std::string& where) {
    const double zc = s.thickness + s.cribHeight;
    const double half = 0.5 * s.topWidth;
    const double bottom = half + s.slope * zc;
    const double heapTop = zc + s.shoulderHeap;
    const double heapOuter = half - s.slope * s.shoulderHeap; // where the heap's top meets the slope
    std::vector<Vec2> right;
    right.push_back({bottom, 0.0});
    if (s.shoulderHeap > 0) {
        right.push_back({heapOuter, heapTop});
        right.push_back({s.shoulderStart, heapTop});
        right.push_back({s.shoulderStart, zc});
    } else {
        right.push_back({half, zc});
    }
    std::vector<Vec2> outline = right;
    for (auto it = right.rbegin(); it != right.rend(); ++it) outline.push_back({-it->x(), it->y()});
    return Polygon(outline, where + " (full section)");
}

BedSectionSize validated(const BedSectionSize& s, const std::string& where) {
    requirePositive(s.topWidth, where, "section.topWidth");
    requirePositive(s.thickness, where, "section.thickness");
    requireNonNegative(s.slope, where, "section.slope");
    requireNonNegative(s.shoulderHeap, where, "section.shoulderHeap");
    requireNonNegative(s.cribHeight, where, "section.cribHeight");
    requirePositive(s.modelLength, where, "section.modelLength");
    const double heapOuter = 0.5 * s.topWidth - s.slope * s.shoulderHeap;
    if (s.shoulderHeap > 0 && !(heapOuter > 0))
        throw InputError(where + ": the shoulder heap cannot fit: with section.slope = " + formatNumber(s.slope) +
                         " and section.shoulderHeap = " + formatNumber(s.shoulderHeap) + " its side slope reaches x = 0 (topWidth/2 - slope * "
                         "shoulderHeap = " + formatNumber(heapOuter) + " m); make section.topWidth wider, or the slope or the heap smaller");
    if (s.shoulderHeap > 0 && !(s.shoulderStart > 0 && s.shoulderStart < heapOuter))
        throw InputError(where, "section.shoulderStart", formatNumber(s.shoulderStart),
                         "(0, " + formatNumber(heapOuter) +
                             "): the heap must begin inside the point where its top meets the side slope "
                             "(topWidth/2 - slope * shoulderHeap)");
    return s;
}
} // namespace

BedSection::BedSection(const BedSectionSize& size, const std::string& where)
    : size_(validated(size, where)), base_(basePolygon(size_, where)), full_(fullPolygon(size_, where)) {}

double BedSection::halfWidthAtFormation() const { return 0.5 * size_.topWidth + size_.slope * cribLevel(); }
double BedSection::halfWidthAtSleeperBase() const { return 0.5 * size_.topWidth + size_.slope * size_.cribHeight; }

} // namespace bdem::geometry
