// Rigid clumps: mass properties of known shapes, and torque-free rotation of an asymmetric clump.
#include "SceneHelpers.h"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

using namespace bdem;
using namespace bdem::test;

TEST(Clump, MassPropertiesOfASingleSphereClump) {
    core::Simulation sim;
    const double r = 0.03, rho = 2600;
    const int m = sim.addMaterial(material(1e7, 1e7, 0.5, rho));
    const int c = sim.addClump({Vec3(1, 2, 3)}, {r}, m);
    const double mass = rho * 4.0 / 3.0 * std::numbers::pi * r * r * r;
    EXPECT_NEAR(sim.clumpMass(c) / mass, 1.0, 1e-3);
    EXPECT_NEAR((sim.clumpPosition(c) - Vec3(1, 2, 3)).norm(), 0.0, 1e-8);
    for (int k = 0; k < 3; ++k) EXPECT_NEAR(sim.clumpPrincipalInertia(c)[k] / (0.4 * mass * r * r), 1.0, 3e-3);
}

TEST(Clump, MassPropertiesOfAnOverlappingRodCountOverlapsOnce) {
    // Five spheres r on a line, spacing r: a capsule-like rod; its volume by the sphere-union formula.
    core::Simulation sim;
    const double r = 0.01;
    const int m = sim.addMaterial(material(1e7, 1e7, 0.5, 1000));
    std::vector<Vec3> centres;
    for (int k = 0; k < 5; ++k) centres.emplace_back(k * r, 0, 0);
    const int c = sim.addClump(centres, std::vector<double>(5, r), m);
    const double sphere = 4.0 / 3.0 * std::numbers::pi * r * r * r;
    const double lens = std::numbers::pi * (4 * r + r) * r * r / 12.0; // two spheres at distance r share this
    EXPECT_NEAR(sim.clumpMass(c) / (1000 * (5 * sphere - 4 * lens)), 1.0, 2e-3);
    EXPECT_NEAR(sim.clumpPosition(c).x(), 2 * r, 1e-8);
    // the long axis is the axis of least inertia: principal frame maps it to body x
    const Vec3 longAxis = sim.clumpOrientation(c) * Vec3::UnitX();
    EXPECT_NEAR(std::abs(longAxis.x()), 1.0, 1e-9);
}

TEST(Clump, SuppliedSolidOverridesTheMembers) {
    core::Simulation sim;
    const int m = sim.addMaterial(material(1e7, 1e7, 0.5));
    const core::MassProperties box = core::solidBox(Vec3(0, 0, 0.1), Vec3(2.6, 0.3, 0.2), 2800);
    // members deliberately off-centre: the solid, not the members, sets mass, centroid and inertia
    const int c = sim.addClump({Vec3(-1, 0, 0.1), Vec3(0.5, 0, 0.1)}, {0.1, 0.1}, m, &box);
    EXPECT_DOUBLE_EQ(sim.clumpMass(c), box.mass);
    EXPECT_NEAR((sim.clumpPosition(c) - Vec3(0, 0, 0.1)).norm(), 0.0, 1e-12);
    const Vec3 expected(box.inertia(0, 0), box.inertia(1, 1), box.inertia(2, 2)); // already ascending
    EXPECT_NEAR((sim.clumpPrincipalInertia(c) - expected).norm(), 0.0, 1e-9 * expected.norm());
    // members stay where they were put
    EXPECT_NEAR((sim.positions()[0] - Vec3(-1, 0, 0.1)).norm(), 0.0, 1e-12);
}

TEST(Clump, TorqueFreeRotationConservesEnergyAndAngularMomentum) {
    core::Simulation sim;
    sim.setSettings(settings());
    const int m = sim.addMaterial(material(1e7, 1e7, 0.5));
    // an asymmetric body: three unequal spheres off a line
    const int c = sim.addClump({Vec3(0, 0, 0), Vec3(0.03, 0.005, 0), Vec3(0.01, 0.025, 0.012)}, {0.02, 0.012, 0.009}, m);
    // spin mostly about the intermediate axis: the unstable case, which tumbles
    const Eigen::Matrix3d axes = sim.clumpOrientation(c).toRotationMatrix();
    sim.setClumpVelocity(c, Vec3(0.1, 0, 0), axes * Vec3(0.3, 30.0, 0.2));
    const core::EnergyLedger start = sim.energy();
    const Vec3 centroid = sim.clumpPosition(c);
    const Vec3 angularMomentum = sim.clumpAngularMomentum(c);
    sim.setTimeStep(1e-5);
    double worstEnergy = 0;
    for (int block = 0; block < 100; ++block) {
        sim.step(1000);
        worstEnergy = std::max(worstEnergy, std::abs(sim.energy().kinetic / start.kinetic - 1.0));
    }
    EXPECT_EQ(sim.stepCount(), 100000);
    EXPECT_LT((sim.clumpAngularMomentum(c) - angularMomentum).norm() / angularMomentum.norm(), 1e-12);
    EXPECT_LT(worstEnergy, 1e-4);
    // it did tumble: the body axis it spun about has moved far
    const Vec3 spinAxisNow = sim.clumpOrientation(c) * Vec3::UnitY();
    const Vec3 spinAxisThen = axes * Vec3::UnitY();
    EXPECT_LT(spinAxisNow.dot(spinAxisThen), 0.9);
    EXPECT_NEAR((sim.clumpPosition(c) - centroid - Vec3(0.1, 0, 0) * sim.time()).norm(), 0.0, 1e-12);
}
