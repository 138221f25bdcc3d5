// One body: free fall against the closed form, and a sphere at rest on a plane.
#include "SceneHelpers.h"

#include <gtest/gtest.h>

#include <cmath>

using namespace bdem;
using namespace bdem::test;

TEST(SingleBody, FreeFallFollowsTheParabola) {
    core::Simulation sim;
    const Vec3 g(0, 0, -9.81);
    sim.setSettings(settings(g));
    const int m = sim.addMaterial(material(1e6, 1e6, 0.5));
    const Vec3 x0(0.1, 0.2, 5.0), v0(1.0, -0.5, 2.0);
    sim.addSphere(x0, 0.01, m, v0);
    const double dt = 1e-4;
    sim.setTimeStep(dt);
    const int steps = 5000;
    sim.step(steps);
    const double t = steps * dt;
    const Vec3 exact = x0 + v0 * t + 0.5 * g * t * t;
    // Leapfrog with the initial velocity taken at t = -dt/2 is exact up to g dt t / 2.
    EXPECT_LT((sim.positions()[0] - exact).norm(), 0.5 * g.norm() * dt * t * 1.001);
    EXPECT_LT((sim.velocities()[0] - (v0 + g * t)).norm(), 1e-9);
    EXPECT_NEAR(sim.time(), t, 1e-12);
}

TEST(SingleBody, SphereAtRestOnAPlaneCarriesItsWeight) {
    core::Simulation sim;
    const Vec3 g(0, 0, -9.81);
    sim.setSettings(settings(g, 0.7));
    const double k = 1e6, r = 0.05;
    const int m = sim.addMaterial(material(k, k, 0.5));
    const int floor = sim.addPlane("floor", Vec3::Zero(), Vec3::UnitZ(), wallMaterial(k, k, 0.5));
    const int s = sim.addSphere(Vec3(0, 0, r + 1e-4), r, m);
    const double weight = sim.sphereMass(s) * 9.81;
    sim.setAutomaticTimeStep(0.5);
    sim.step(40000);
    EXPECT_NEAR(sim.walls()[floor].force.z() / weight, 1.0, 1e-6);
    EXPECT_NEAR((r - sim.positions()[s].z()) / (weight / k), 1.0, 1e-6);
    EXPECT_LT(sim.unbalancedForceRatio(), 1e-6);
}
