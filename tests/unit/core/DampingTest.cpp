#include "bdem/core/Damping.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <random>

using bdem::core::localDampingForce;

namespace {
// the law as it was written first, with a branch on the velocity's sign
double branchedDamping(double force, double velocity, double alpha) {
    if (velocity > 0) return -alpha * std::abs(force);
    if (velocity < 0) return alpha * std::abs(force);
    return 0.0;
}

bool sameBits(double a, double b) { return std::memcmp(&a, &b, sizeof a) == 0; }
} // namespace

TEST(LocalDamping, OpposesTheVelocityWithAlphaTimesTheForce) {
    EXPECT_EQ(localDampingForce(-2.0, 3.0, 0.7), -1.4);
    EXPECT_EQ(localDampingForce(2.0, -3.0, 0.7), 1.4);
    EXPECT_EQ(localDampingForce(2.0, 0.0, 0.7), 0.0);
    EXPECT_EQ(localDampingForce(2.0, std::nan(""), 0.7), 0.0);
}

TEST(LocalDamping, GivesTheBitsOfTheBranchedLaw) {
    std::mt19937_64 rng(7);
    std::uniform_real_distribution<double> unit(-1, 1);
    const double special[] = {0.0, -0.0, 1e-300, -1e-300, 5e-324, -5e-324, 1e300, -1e300};
    for (int k = 0; k < 200000; ++k) {
        const double force = k < 64 ? special[k % 8] : unit(rng) * std::pow(10.0, 12 * unit(rng));
        const double velocity = k < 64 ? special[(k / 8) % 8] : unit(rng) * std::pow(10.0, 8 * unit(rng));
        for (double alpha : {0.0, 0.3, 0.7, 0.99}) {
            const double expected = branchedDamping(force, velocity, alpha), got = localDampingForce(force, velocity, alpha);
            ASSERT_TRUE(sameBits(expected, got)) << "force " << force << ", velocity " << velocity << ", alpha " << alpha << ": "
                                                 << got << " instead of " << expected;
        }
    }
}
