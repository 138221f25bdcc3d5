#include "bdem/core/Rotation.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>

using bdem::core::sineCosine;

namespace {
// distance in units in the last place of the reference
double ulps(double value, double reference) {
    const double ulp = std::nextafter(std::abs(reference), std::numeric_limits<double>::infinity()) - std::abs(reference);
    return std::abs(value - reference) / ulp;
}
} // namespace

namespace {
// the largest distance from libm's sine and cosine, in ulps, over 200 001 angles evenly in [-limit, limit]
struct WorstUlps {
    double sine = 0, cosine = 0;
};
WorstUlps worstUlpsUpTo(double limit) {
    WorstUlps worst;
    for (int k = -100000; k <= 100000; ++k) {
        const double angle = limit * k / 100000.0;
        const auto sc = sineCosine(angle);
        if (angle != 0) worst.sine = std::max(worst.sine, ulps(sc.sine, std::sin(angle)));
        worst.cosine = std::max(worst.cosine, ulps(sc.cosine, std::cos(angle)));
    }
    return worst;
}
} // namespace

TEST(SineCosine, MatchesLibmWithinAnUlpWhereTheSeriesIsUsed) {
    const WorstUlps worst = worstUlpsUpTo(0.0999999);
    EXPECT_LE(worst.sine, 1.0);
    EXPECT_LE(worst.cosine, 1.0);
}

TEST(SineCosine, MatchesLibmWithinAnUlpOnTheShortSeries) {
    // up to the switch to the longer series at 1e-3 rad, and just past it
    const WorstUlps worst = worstUlpsUpTo(1.00001e-3);
    EXPECT_LE(worst.sine, 1.0);
    EXPECT_LE(worst.cosine, 1.0);
}

TEST(SineCosine, TinyAnglesKeepTheirSign) {
    for (double angle : {1e-300, -1e-300, 1e-12, -1e-12, 3e-9, -3e-9}) {
        const auto sc = sineCosine(angle);
        EXPECT_EQ(sc.sine, angle); // sin x = x to the last bit below about 1e-8
        EXPECT_EQ(sc.cosine, std::cos(angle));
    }
    EXPECT_EQ(sineCosine(0.0).sine, 0.0);
    EXPECT_EQ(sineCosine(0.0).cosine, 1.0);
}

TEST(SineCosine, LargeAnglesAreLibms) {
    for (double angle : {0.1, -0.1, 0.5, 3.0, -40.0}) {
        const auto sc = sineCosine(angle);
        EXPECT_EQ(sc.sine, std::sin(angle));
        EXPECT_EQ(sc.cosine, std::cos(angle));
    }
    EXPECT_TRUE(std::isnan(sineCosine(std::numeric_limits<double>::quiet_NaN()).sine));
}
