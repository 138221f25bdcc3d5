// Saving and restoring the engine state: continuing from a saved state must give the same bits as a run
// that never stopped, and removing spheres must keep the history of what stays.
#include "SceneHelpers.h"

#include "bdem/base/Error.h"
#include "bdem/core/State.h"

#include <gtest/gtest.h>

#include <cstring>

using namespace bdem;
using namespace bdem::test;

namespace {
bool sameBits(const std::vector<Vec3>& a, const std::vector<Vec3>& b) {
    return a.size() == b.size() && std::memcmp(a.data(), b.data(), a.size() * sizeof(Vec3)) == 0;
}

void expectSameRun(core::Simulation& a, core::Simulation& b) {
    EXPECT_TRUE(sameBits(a.positions(), b.positions())) << "positions differ";
    EXPECT_TRUE(sameBits(a.velocities(), b.velocities())) << "velocities differ";
    EXPECT_TRUE(sameBits(a.angularVelocities(), b.angularVelocities())) << "spins differ";
    EXPECT_EQ(a.time(), b.time());
    EXPECT_EQ(a.stepCount(), b.stepCount());
    EXPECT_EQ(a.neighbourBuilds(), b.neighbourBuilds());
    EXPECT_EQ(a.bondBreaks().size(), b.bondBreaks().size());
    EXPECT_EQ(a.brokenInShear(), b.brokenInShear());
    const core::EnergyLedger ea = a.energy(), eb = b.energy();
    EXPECT_EQ(ea.residual(), eb.residual());
    EXPECT_EQ(ea.frictionDissipated, eb.frictionDissipated);
    for (std::size_t c = 0; c < a.clumpCount(); ++c)
        EXPECT_EQ(std::memcmp(a.clumpOrientation(static_cast<int>(c)).coeffs().data(),
                              b.clumpOrientation(static_cast<int>(c)).coeffs().data(), 4 * sizeof(double)),
                  0);
}
} // namespace

TEST(State, ContinuingFromASavedStateIsBitIdentical) {
    core::Simulation straight, first;
    buildEveryFeatureScene(straight, 2);
    buildEveryFeatureScene(first, 2);
    for (core::Simulation* sim : {&straight, &first}) {
        sim->setAutomaticTimeStep(0.5);
        sim->setWallServo(5, Vec3(0, 0, -1), 0.5, 1e-3, 0.05);
        sim->setClumpExternalLoad(0, Vec3(0.1, 0, 0), Vec3(0, 0, 1e-4));
    }
    straight.step(6000);
    first.step(3000);
    const core::State saved = first.saveState();
    core::Simulation resumed;
    resumed.loadState(saved);
    resumed.step(3000);
    ASSERT_FALSE(straight.bondBreaks().empty());
    expectSameRun(straight, resumed);
}

TEST(State, ASceneNotYetStartedRoundTrips) {
    core::Simulation a, b;
    buildEveryFeatureScene(a, 1);
    b.loadState(a.saveState());
    a.setAutomaticTimeStep(0.5);
    b.setAutomaticTimeStep(0.5);
    a.step(500);
    b.step(500);
    expectSameRun(a, b);
}

TEST(State, KeepSpheresDropsBodiesAndKeepsTheRestsHistory) {
    core::Simulation sim;
    buildEveryFeatureScene(sim, 1);
    sim.setAutomaticTimeStep(0.5);
    sim.step(4000);
    const core::State full = sim.saveState();
    // a sheared contact between free spheres, to follow through the removal
    int si = -1, sj = -1;
    Vec3 history = Vec3::Zero();
    for (std::size_t i = 0; i < full.radius.size() && si < 0; ++i)
        for (int p = full.pairStart[i]; p < full.pairStart[i + 1]; ++p)
            if (full.pairShear[p].norm() > 0 && full.clump[i] < 0 && full.clump[full.pairJ[p]] < 0) {
                si = static_cast<int>(i);
                sj = full.pairJ[p];
                history = full.pairShear[p];
                break;
            }
    ASSERT_GE(si, 0) << "the scene should have a sheared contact";
    std::vector<bool> keep(full.radius.size(), true);
    for (std::size_t s = 0; s < keep.size(); ++s)
        if (full.clump[s] < 0 && s % 2 == 1 && static_cast<int>(s) != si && static_cast<int>(s) != sj) keep[s] = false;
    const core::State part = core::keepSpheres(full, keep);
    std::size_t kept = 0;
    for (bool k : keep) kept += k;
    ASSERT_EQ(part.radius.size(), kept);
    EXPECT_EQ(part.clumpMass.size(), full.clumpMass.size());
    core::Simulation rest;
    rest.loadState(part);
    int ni = 0, nj = 0;
    for (int k = 0; k < si; ++k) ni += keep[k];
    for (int k = 0; k < sj; ++k) nj += keep[k];
    Vec3 shear;
    ASSERT_TRUE(rest.pairShearForce(ni, nj, shear));
    EXPECT_EQ(shear, history);
    EXPECT_NEAR(rest.energy().residual(), 0.0, 1e-12 * std::abs(rest.energy().mechanical()) + 1e-15);
    rest.step(1000); // and it runs on
    EXPECT_EQ(rest.sphereCount(), kept);
}

TEST(State, SplittingAClumpIsRefused) {
    core::Simulation sim;
    buildEveryFeatureScene(sim, 1);
    const core::State full = sim.saveState();
    std::vector<bool> keep(full.radius.size(), true);
    keep[static_cast<std::size_t>(full.clumpBegin[0])] = false;
    EXPECT_THROW(core::keepSpheres(full, keep), InputError);
}

TEST(State, InconsistentTablesAreRefused) {
    core::Simulation sim;
    buildEveryFeatureScene(sim, 1);
    sim.setAutomaticTimeStep(0.5);
    sim.step(10);
    core::State broken = sim.saveState();
    broken.velocity.pop_back();
    core::Simulation other;
    EXPECT_THROW(other.loadState(broken), InputError);
    core::State badIndex = sim.saveState();
    badIndex.pairJ[0] = static_cast<std::int32_t>(badIndex.radius.size() + 5);
    EXPECT_THROW(other.loadState(badIndex), InputError);
}

TEST(State, ALedgerRestartedFromAStateStartsFromZeroExchange) {
    // work done by a servo plate before the restart must not count in the new balance
    core::Simulation sim;
    buildEveryFeatureScene(sim, 1);
    sim.setAutomaticTimeStep(0.5);
    sim.setWallServo(5, Vec3(0, 0, -1), 0.5, 1e-3, 0.05);
    sim.step(3000);
    core::State state = sim.saveState();
    ASSERT_NE(state.boundaryWork, 0.0);
    state.energyStarted = false;
    state.prepared = false;
    core::Simulation again;
    again.loadState(state);
    again.setAutomaticTimeStep(0.5);
    again.step(1);
    const core::EnergyLedger e = again.energy();
    EXPECT_LT(std::abs(e.boundaryWork), 1e-3 * std::abs(state.boundaryWork));
    EXPECT_LT(std::abs(e.residual()), 1e-4 * std::abs(e.mechanical()));
}
