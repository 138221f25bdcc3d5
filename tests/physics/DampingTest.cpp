// PFC local damping on a one-degree-of-freedom spring: per cycle the energy falls by the factor
// ((1 - alpha) / (1 + alpha))^2, i.e. by 4 alpha for small alpha (alpha = pi xi).
#include "SceneHelpers.h"

#include <gtest/gtest.h>

#include <cmath>
#include <vector>

using namespace bdem;
using namespace bdem::test;

namespace {
/// Energy ratio between successive positive peaks of a sphere on an unbreakable bond to a fixed sphere.
double energyRatioPerCycle(double alpha) {
    core::Simulation sim;
    sim.setSettings(settings(Vec3::Zero(), alpha));
    const double r = 0.01;
    const int mass = addBondedOscillator(sim, 2e6, r, Vec3(0.1, 0, 0));
    sim.setTimeStep(0.005 * sim.criticalTimeStep());
    std::vector<double> peaks;
    double previous = 0, beforePrevious = 0;
    while (peaks.size() < 4 && sim.stepCount() < 10000000) {
        sim.step(1);
        const double x = sim.positions()[mass].x() - 2 * r;
        if (previous > 0 && previous > beforePrevious && previous >= x) peaks.push_back(previous);
        beforePrevious = previous;
        previous = x;
    }
    EXPECT_EQ(peaks.size(), 4u);
    // energy ~ amplitude^2; average over three cycles
    return std::pow(peaks[3] / peaks[0], 2.0 / 3.0);
}
} // namespace

TEST(LocalDamping, SmallAlphaLosesFourAlphaPerCycle) {
    const double alpha = 0.01;
    const double loss = 1.0 - energyRatioPerCycle(alpha);
    EXPECT_NEAR(loss / (4 * alpha), 1.0, 0.03);
}

TEST(LocalDamping, ExactRatioForLargerAlpha) {
    for (double alpha : {0.1, 0.157, 0.3}) {
        const double expected = std::pow((1 - alpha) / (1 + alpha), 2);
        EXPECT_NEAR(energyRatioPerCycle(alpha) / expected, 1.0, 5e-3) << "alpha " << alpha;
    }
}

TEST(LocalDamping, NoDampingKeepsTheAmplitude) {
    EXPECT_NEAR(energyRatioPerCycle(0.0), 1.0, 1e-4);
}
