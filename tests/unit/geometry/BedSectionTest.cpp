// The code cross-section and the polygon inside tests behind it.
#include "bdem/base/Error.h"
#include "bdem/geometry/BedSection.h"

#include <gtest/gtest.h>

using namespace bdem;
using namespace bdem::geometry;

TEST(BedSection, DefaultDimensionsGiveTheCodeSection) {
    const BedSection s(BedSectionSize{}, "test");
    // base: trapezoid from the formation to the sleeper base
    const double zc = 0.35 + 0.185;
    const double bottom = 1.8 + 1.75 * zc, top = 1.8 + 1.75 * 0.185;
    EXPECT_NEAR(s.halfWidthAtFormation(), bottom, 1e-12);
    EXPECT_NEAR(s.base().area(), 0.35 * (bottom + top), 1e-12);
    EXPECT_TRUE(s.base().contains({0, 0.1}));
    EXPECT_TRUE(s.base().contains({top - 1e-6, 0.35 - 1e-6}));
    EXPECT_FALSE(s.base().contains({0, 0.36}));
    EXPECT_FALSE(s.base().contains({bottom + 1e-6, 0.0}));
    // full: the heap top at zc + 0.15 from the sleeper end to where it meets the slope
    EXPECT_TRUE(s.full().contains({1.4, zc + 0.14}));
    EXPECT_FALSE(s.full().contains({1.4, zc + 0.16}));
    EXPECT_FALSE(s.full().contains({0.0, zc + 0.01})); // above the crib
    EXPECT_TRUE(s.full().contains({0.0, zc - 0.01}));
    const auto [floor, surface] = s.full().verticalExtent(1.8);
    EXPECT_NEAR(floor, 0.0, 1e-12);
    EXPECT_NEAR(surface, zc, 1e-12); // the slope passes through the top width at the crib level
    // full area = the trapezoid up to the crib level + two heaps (trapezoids 0.15 high between the
    // sleeper end and the slope)
    const double heapOuter = 1.8 - 1.75 * 0.15;
    const double heaps = 2 * 0.15 * 0.5 * ((1.8 - 1.3) + (heapOuter - 1.3));
    EXPECT_NEAR(s.full().area(), 0.5 * zc * (2 * bottom + 3.6) + heaps, 1e-9);
}

TEST(BedSection, ImpossibleDimensionsAreRefused) {
    BedSectionSize size;
    size.thickness = -0.1;
    EXPECT_THROW(BedSection(size, "constant/bedSection"), InputError);
    size = BedSectionSize{};
    size.shoulderStart = 1.7; // beyond where the heap meets the slope
    try {
        BedSection section(size, "constant/bedSection");
        FAIL();
    } catch (const InputError& e) {
        EXPECT_NE(std::string(e.what()).find("section.shoulderStart"), std::string::npos) << e.what();
    }
}

TEST(Polygon, SelfCrossingOutlinesAreRefused) {
    EXPECT_THROW(Polygon({{0, 0}, {1, 1}, {1, 0}, {0, 1}}, "bow tie"), InputError);
    EXPECT_THROW(Polygon({{0, 0}, {1, 1}}, "line"), InputError);
    const Polygon square({{0, 0}, {0, 1}, {1, 1}, {1, 0}}, "clockwise square");
    EXPECT_DOUBLE_EQ(square.area(), 1.0);
    EXPECT_NEAR(square.distanceToBoundary({0.5, 0.25}), 0.25, 1e-15);
}
