// The time per phase that the tools print: booked only when timing is on, never more than the wall time
// of the steps, and with a rebuild booked as such.
#include "SceneHelpers.h"
#include "bdem/base/Log.h"
#include "bdem/base/Progress.h"

#include <gtest/gtest.h>

using namespace bdem;
using namespace bdem::test;

namespace {
double bookedSeconds() {
    double total = 0;
    for (int k = 0; k < static_cast<int>(Phase::Count); ++k) total += phaseSeconds(static_cast<Phase>(k));
    return total;
}

void pileOfSpheres(core::Simulation& sim) {
    sim.setSettings(settings());
    const int m = sim.addMaterial(material(1e6, 1e6, 0.3));
    for (int k = 0; k < 200; ++k)
        sim.addSphere(Vec3(0.021 * (k % 10), 0.021 * ((k / 10) % 5), 0.021 * (k / 50)), 0.01, m, Vec3(0, 0, -0.5));
    sim.setTimeStep(1e-5, true);
}
} // namespace

TEST(PhaseTiming, NothingIsBookedWhileTimingIsOff) {
    setPhaseTiming(false);
    const double before = bookedSeconds();
    core::Simulation sim;
    pileOfSpheres(sim);
    sim.step(200);
    EXPECT_EQ(bookedSeconds(), before);
}

TEST(PhaseTiming, PhasesAddUpToNoMoreThanTheStepsTookAndRebuildsAreBooked) {
    core::Simulation sim;
    pileOfSpheres(sim);
    sim.step(1); // the first list is built here, outside the timed part
    const double before = bookedSeconds();
    const double rebuildBefore = phaseSeconds(Phase::Rebuild);
    const std::int64_t buildsBefore = sim.neighbourBuilds();
    setPhaseTiming(true);
    Stopwatch clock;
    sim.step(3000);
    const double wall = clock.seconds();
    setPhaseTiming(false);
    const double booked = bookedSeconds() - before;
    EXPECT_GT(booked, 0.0);
    EXPECT_LE(booked, wall);
    EXPECT_GT(phaseSeconds(Phase::PairForces), 0.0);
    EXPECT_GT(phaseSeconds(Phase::Integrate), 0.0);
    ASSERT_GT(sim.neighbourBuilds(), buildsBefore) << "the spheres fall 15 mm: the lists must be rebuilt";
    EXPECT_GT(phaseSeconds(Phase::Rebuild), rebuildBefore);
    EXPECT_EQ(phaseSeconds(Phase::MirrorPairs), 0.0) << "a scene without mirror planes has no mirror phase";
}

TEST(PhaseTiming, SharesAreListedLargestFirstWithTheTimeOutsideTheLoop) {
    // far more than the other tests here book, when they run in the same process
    addPhaseSeconds(Phase::Loads, 30.0);
    addPhaseSeconds(Phase::PairForces, 10.0);
    const double inLoop = bookedSeconds();
    const std::string shares = phaseShares(2.0 * inLoop);
    EXPECT_EQ(shares.find("outside the step loop 50.0 %"), 0u) << shares;
    EXPECT_NE(shares.find(", loads 3"), std::string::npos) << shares;
    EXPECT_LT(shares.find("loads"), shares.find("pair forces")) << shares;
}
