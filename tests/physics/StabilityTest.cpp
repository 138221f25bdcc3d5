// Numerical stability at the extremes of every parameter, at the engine's computed step; and the
// refusal of, and guard against, a step above the critical one.
#include "SceneHelpers.h"

#include "bdem/base/Error.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

using namespace bdem;
using namespace bdem::test;

namespace {
struct Extreme {
    double stiffness = 1e7, radius = 0.01, friction = 0.5, alpha = 0.0;
};

std::string describe(const Extreme& e) {
    return "k " + formatNumber(e.stiffness) + ", r " + formatNumber(e.radius) + ", mu " + formatNumber(e.friction) +
           ", alpha " + formatNumber(e.alpha);
}

/// A 4 x 4 x 4 pile of slightly overlapping spheres in a box under gravity, run for `duration` seconds
/// at the automatic step. Returns the energy that appeared from nowhere, as a fraction of the energy
/// exchanged (kinetic + stored at the start, and the potential of one radius of fall).
double runPile(const Extreme& e, double safety = 0.5, double duration = 0.0) {
    core::Simulation sim;
    sim.setSettings(settings(Vec3(0, 0, -9.81), e.alpha));
    const double r = e.radius;
    const int m = sim.addMaterial(material(e.stiffness, e.stiffness, e.friction));
    addBox(sim, Vec3::Constant(-r), Vec3(7 * r, 7 * r, 20 * r), wallMaterial(e.stiffness, e.stiffness, e.friction));
    addLattice(sim, m, 4, 4, 4, Vec3::Zero(), 1.995 * r, 0.99 * r, r, 0.0, 0.1 * std::sqrt(9.81 * r), 3);
    sim.setAutomaticTimeStep(safety);
    const core::EnergyLedger start = sim.energy();
    if (duration > 0) {
        while (sim.time() < duration) sim.step(100);
    } else {
        sim.step(4000);
    }
    const core::EnergyLedger end = sim.energy();
    for (const Vec3& x : sim.positions()) EXPECT_TRUE(x.allFinite()) << describe(e);
    const double gained = end.mechanical() + end.frictionDissipated + end.dampingDissipated - start.mechanical();
    const double scale = start.kinetic + start.contactStrain + 64 * sim.sphereMass(0) * 9.81 * r;
    return gained / scale;
}
} // namespace

// At the recommended safety factor 0.5 every extreme runs without the energy growing by more than a
// few percent of what the pile exchanges in 4000 steps.
TEST(Stability, StiffnessExtremes) {
    for (double k : {1e5, 1e11}) EXPECT_LT(runPile(Extreme{k, 0.01, 0.5, 0.0}), 0.05) << k;
}

TEST(Stability, RadiusExtremes) {
    for (double r : {1e-3, 0.2}) EXPECT_LT(runPile(Extreme{1e8, r, 0.5, 0.0}), 0.05) << r;
    EXPECT_LT(runPile(Extreme{1e5, 0.2, 0.5, 0.0}), 0.05);
    EXPECT_LT(runPile(Extreme{1e11, 1e-3, 0.5, 0.0}), 0.05);
}

TEST(Stability, FrictionExtremes) {
    EXPECT_LT(runPile(Extreme{1e7, 0.01, 0.0, 0.0}), 0.01);
    EXPECT_LT(runPile(Extreme{1e7, 0.01, 1e3, 0.0}), 0.10);
}

TEST(Stability, NoSlipEnergyErrorIsFirstOrderInTheStep) {
    // With friction so high that nothing slips, the incremental shear spring of rolling contacts gains
    // energy at first order in dt (the increment is projected on the end-of-step plane). It must shrink
    // with the step, which tells a discretisation error from an instability.
    const Extreme noSlip{1e7, 0.01, 1e3, 0.0};
    const double coarse = runPile(noSlip, 0.5, 0.05), fine = runPile(noSlip, 0.25, 0.05);
    std::printf("[ measured ] no-slip pile over 0.05 s: energy gained %.4f (safety 0.5), %.4f (0.25)\n", coarse, fine);
    EXPECT_LT(fine, 0.65 * coarse);
    EXPECT_LT(coarse, 0.2);
}

TEST(Stability, DampingExtremes) {
    for (double alpha : {0.0, 0.99}) EXPECT_LT(runPile(Extreme{1e7, 0.01, 0.5, alpha}), 0.05) << alpha;
}

TEST(Stability, HeavyClumpOnSmallSpheres) {
    // mass ratio 1e5: a sleeper-like block resting in the hollows of a confined layer of small spheres
    core::Simulation sim;
    sim.setSettings(settings(Vec3(0, 0, -9.81), 0.3));
    const double r = 0.01, k = 1e8;
    const int m = sim.addMaterial(material(k, k, 0.5));
    addBox(sim, Vec3(-r, -r, 0), Vec3(19 * r, 7 * r, 1.0), wallMaterial(k, k, 0.5));
    addLattice(sim, m, 10, 4, 1, Vec3(0.0, 0.0, r), 2.0 * r, r, r, 0.0, 0.0, 1);
    const double sphereMass = sim.sphereMass(0);
    const double restHeight = r + std::sqrt(2.0) * r; // a member touching the four spheres below it
    std::vector<Vec3> centres;
    for (int i = 0; i < 9; ++i)
        for (int j = 0; j < 3; ++j) centres.emplace_back(r + 2 * r * i, r + 2 * r * j, restHeight);
    core::MassProperties block = core::solidBox(Vec3(9 * r, 3 * r, restHeight), Vec3(18 * r, 6 * r, 2 * r), 1.0);
    const double scale = 1e5 * sphereMass / block.mass;
    block.mass *= scale;
    block.inertia *= scale;
    const int c = sim.addClump(centres, std::vector<double>(centres.size(), r), m, &block);
    ASSERT_NEAR(sim.clumpMass(c) / sphereMass, 1e5, 1e-6);
    sim.setAutomaticTimeStep(0.8);
    sim.step(20000);
    for (const Vec3& x : sim.positions()) ASSERT_TRUE(x.allFinite());
    // it rests on the layer: the weight shared by 4 x 27 contacts at 45 degrees (plus the floor below)
    const double contactSag = sim.clumpMass(c) * 9.81 / (108 * k * std::sqrt(0.5));
    EXPECT_LT(std::abs(sim.clumpPosition(c).z() - restHeight), 20 * contactSag);
    EXPECT_LT(sim.clumpVelocity(c).norm(), 1e-3);
}

namespace {
/// One sphere on an unbreakable bond to a fixed anchor, excited in its stiffest (shear-rotation) mode.
/// For this system the computed critical step is exact.
void buildOscillator(core::Simulation& sim) {
    sim.setSettings(settings());
    addBondedOscillator(sim, 2e6, 0.01, Vec3(0.01, 0.01, 0.0));
}
} // namespace

TEST(Stability, StepAboveCriticalIsRefused) {
    core::Simulation sim;
    buildOscillator(sim);
    const double critical = sim.criticalTimeStep();
    try {
        sim.setTimeStep(1.5 * critical);
        FAIL() << "a step of 1.5x the critical one was accepted";
    } catch (const InputError& e) {
        EXPECT_NE(std::string(e.what()).find("critical"), std::string::npos) << e.what();
    }
}

TEST(Stability, ForcedStepAboveCriticalIsStoppedByTheGuards) {
    core::Simulation sim;
    buildOscillator(sim);
    sim.setTimeStep(1.5 * sim.criticalTimeStep(), true);
    try {
        sim.step(100000);
        FAIL() << "an unstable run went on for 100000 steps";
    } catch (const NumericalError& e) {
        const std::string text = e.what();
        EXPECT_NE(text.find("step"), std::string::npos) << text;
        EXPECT_NE(text.find("sphere 1"), std::string::npos) << text;
        EXPECT_NE(text.find("time step"), std::string::npos) << text; // the likely cause is named
    }
}

TEST(Stability, JustBelowCriticalRunsStably) {
    core::Simulation sim;
    buildOscillator(sim);
    sim.setTimeStep(0.95 * sim.criticalTimeStep());
    EXPECT_NO_THROW(sim.step(100000));
    EXPECT_LT(sim.velocities()[1].norm(), 0.1);
}
