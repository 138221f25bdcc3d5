// Contact bonds: a pulled bond breaks in tension at its normal strength, a sheared one in shear at its
// shear strength and then acts as a frictional contact; broken bonds never re-form.
#include "SceneHelpers.h"

#include <gtest/gtest.h>

#include <cmath>

using namespace bdem;
using namespace bdem::test;

namespace {
constexpr double r = 0.01, k = 1e8, strength = 3000.0, mu = 0.5;

struct Pair {
    core::Simulation sim;
    int a = -1, b = -1;
};

void makeBondedPair(Pair& p) {
    p.sim.setSettings(settings());
    const int m = p.sim.addMaterial(material(k, k, mu));
    p.a = p.sim.addSphere(Vec3::Zero(), r, m, Vec3::Zero(), 7);
    p.b = p.sim.addSphere(Vec3(2 * r, 0, 0), r, m, Vec3::Zero(), 7);
    p.sim.setSphereDofs(p.a, core::FixAll);
    p.sim.setSphereDofs(p.b, core::FixAll);
    p.sim.addBond(p.a, p.b, core::BondStrength{strength, strength});
    p.sim.setTimeStep(1e-6);
}
} // namespace

TEST(Bond, BreaksInTensionAtTheNormalStrength) {
    Pair p;
    makeBondedPair(p);
    const double v = 1e-2;
    p.sim.setSphereVelocity(p.b, Vec3(v, 0, 0), Vec3::Zero());
    double lastTension = 0;
    while (p.sim.brokenInTension() == 0 && p.sim.stepCount() < 100000) {
        p.sim.step(1);
        if (p.sim.brokenInTension() == 0) lastTension = p.sim.pairForce(p.a, p.b).x(); // pull on a: +x
    }
    ASSERT_EQ(p.sim.brokenInTension(), 1u);
    EXPECT_EQ(p.sim.brokenInShear(), 0u);
    const core::BondBreak& record = p.sim.bondBreaks().at(0);
    EXPECT_EQ(record.mode, core::BondState::BrokenTension);
    // the bond held up to the strength, within one step of stretching
    EXPECT_LT(lastTension, strength);
    EXPECT_GE(-record.normalForce, strength);
    EXPECT_LT(-record.normalForce - strength, k * v * 1e-6 * 1.01);
    EXPECT_NEAR(record.time, strength / (k * v), 2e-6);
    EXPECT_EQ(record.group, 7);
    EXPECT_NEAR((record.position - Vec3(r, 0, 0)).norm(), 0.0, 1e-4);
    EXPECT_EQ(p.sim.bonds()[record.bond].state, core::BondState::BrokenTension);
    // forces are zero once broken
    p.sim.step(1);
    EXPECT_EQ(p.sim.pairForce(p.a, p.b).norm(), 0.0);
}

TEST(Bond, BrokenBondNeverReforms) {
    Pair p;
    makeBondedPair(p);
    p.sim.setSphereVelocity(p.b, Vec3(1e-2, 0, 0), Vec3::Zero());
    p.sim.step(5000); // 5e-5 m apart: broken in tension
    ASSERT_EQ(p.sim.brokenInTension(), 1u);
    p.sim.setSphereVelocity(p.b, Vec3(-1e-2, 0, 0), Vec3::Zero());
    p.sim.step(10000); // pushed back into compression
    EXPECT_LT(p.sim.pairForce(p.a, p.b).x(), 0.0); // compression pushes a towards -x
    p.sim.setSphereVelocity(p.b, Vec3(1e-2, 0, 0), Vec3::Zero());
    p.sim.step(10000); // pulled apart again: no tension can be carried
    EXPECT_LE(p.sim.pairForce(p.a, p.b).x(), 0.0);
    EXPECT_EQ(p.sim.bondBreaks().size(), 1u);
}

TEST(Bond, BreaksInShearThenSlidesFrictionally) {
    Pair p;
    makeBondedPair(p);
    // compress to a normal force of 5 kN (friction limit 2.5 kN, below the 3 kN shear strength)
    const double squeeze = 5000.0 / k;
    p.sim.setSphereVelocity(p.b, Vec3(-squeeze / 1e-3, 0, 0), Vec3::Zero());
    p.sim.step(1000);
    p.sim.setSphereVelocity(p.b, Vec3(0, 1e-2, 0), Vec3::Zero());
    double lastShear = 0;
    while (p.sim.brokenInShear() == 0 && p.sim.stepCount() < 200000) {
        p.sim.step(1);
        if (p.sim.brokenInShear() == 0) lastShear = p.sim.pairForce(p.a, p.b).y();
    }
    ASSERT_EQ(p.sim.brokenInShear(), 1u);
    EXPECT_EQ(p.sim.brokenInTension(), 0u);
    const core::BondBreak& record = p.sim.bondBreaks().at(0);
    EXPECT_EQ(record.mode, core::BondState::BrokenShear);
    EXPECT_LT(lastShear, strength * 1.0001);
    EXPECT_GE(record.shearForce, strength);
    EXPECT_LT(record.shearForce - strength, k * 1e-2 * 1e-6 * 1.01);
    EXPECT_NEAR(record.normalForce, 5000.0, 10.0);
    // now a frictional contact: the shear force is held at mu * Fn while b keeps sliding
    p.sim.step(2000);
    const Vec3 f = p.sim.pairForce(p.a, p.b);
    // the force belongs to the positions before the last move
    const double dt = p.sim.timeStep();
    const Vec3 n = ((p.sim.positions()[p.b] - dt * p.sim.velocities()[p.b]) - p.sim.positions()[p.a]).normalized();
    const double normal = -f.dot(n);
    const double shear = (f - f.dot(n) * n).norm();
    EXPECT_GT(normal, 4000.0);
    EXPECT_NEAR(shear / (mu * normal), 1.0, 1e-9);
    EXPECT_EQ(p.sim.bondBreaks().size(), 1u);
}

TEST(Bond, IntactBondCarriesTensionWithoutSlip) {
    Pair p;
    makeBondedPair(p);
    p.sim.setSphereVelocity(p.b, Vec3(1e-3, 1e-3, 0), Vec3::Zero());
    p.sim.step(1000); // 1e-6 m apart and 1e-6 m sheared: 100 N each, far below strength
    const Vec3 f = p.sim.pairForce(p.a, p.b);
    EXPECT_NEAR(f.x(), 100.0, 1.0); // tension pulls a towards b
    EXPECT_NEAR(f.y(), 100.0, 1.0); // shear drags a with b; no Coulomb cap although there is tension
    EXPECT_EQ(p.sim.bondBreaks().size(), 0u);
}
