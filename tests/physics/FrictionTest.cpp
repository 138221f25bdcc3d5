// Coulomb friction: a block-like clump on an incline sticks below the friction angle and slides with
// a = g (sin theta - mu cos theta) above it; a sphere launched sliding starts to roll at 5/7 v0.
#include "SceneHelpers.h"

#include <gtest/gtest.h>

#include <cmath>

using namespace bdem;
using namespace bdem::test;

namespace {
struct Incline {
    core::Simulation sim;
    int clump = -1;
};

/// A flat 2x2 clump settled on the plane z = 0 under normal gravity, then gravity tilted by theta
/// about y (the incline), so that the downhill direction is +x.
void settleOnIncline(Incline& scene, double theta, double mu) {
    core::Simulation& sim = scene.sim;
    const double g = 9.81, r = 0.01, k = 1e6;
    sim.setSettings(settings(Vec3(0, 0, -g)));
    const int m = sim.addMaterial(material(k, k, mu, 2600, 0.2));
    sim.addPlane("incline", Vec3::Zero(), Vec3::UnitZ(), wallMaterial(k, k, mu, 0.2));
    std::vector<Vec3> centres;
    for (int i = 0; i < 2; ++i)
        for (int j = 0; j < 2; ++j) centres.emplace_back(0.015 * i, 0.015 * j, r + 1e-5);
    scene.clump = sim.addClump(centres, std::vector<double>(4, r), m);
    sim.setAutomaticTimeStep(0.2);
    sim.step(20000); // the normal dashpot removes the bounce
    core::Settings s = sim.settings();
    s.gravity = g * Vec3(std::sin(theta), 0, -std::cos(theta));
    sim.setSettings(s);
}
} // namespace

TEST(Friction, ClumpSticksBelowTheFrictionAngle) {
    Incline scene;
    const double mu = 0.5, theta = std::atan(0.3);
    settleOnIncline(scene, theta, mu);
    const Vec3 start = scene.sim.clumpPosition(scene.clump);
    scene.sim.step(20000);
    EXPECT_LT((scene.sim.clumpPosition(scene.clump) - start).norm(), 1e-5); // elastic shear only
    EXPECT_LT(scene.sim.clumpVelocity(scene.clump).norm(), 1e-3);
}

TEST(Friction, ClumpSlidesWithTheCoulombAcceleration) {
    Incline scene;
    const double mu = 0.5, theta = std::atan(0.8), g = 9.81;
    settleOnIncline(scene, theta, mu);
    scene.sim.step(5000); // let the shear springs reach the slip limit
    const double v0 = scene.sim.clumpVelocity(scene.clump).x();
    const double t0 = scene.sim.time();
    scene.sim.step(20000);
    const double a = (scene.sim.clumpVelocity(scene.clump).x() - v0) / (scene.sim.time() - t0);
    EXPECT_NEAR(a / (g * (std::sin(theta) - mu * std::cos(theta))), 1.0, 0.01);
}

TEST(Friction, SlidingSphereRollsAtFiveSevenths) {
    core::Simulation sim;
    const double g = 9.81, r = 0.01, k = 1e6, mu = 0.3, v0 = 1.0;
    sim.setSettings(settings(Vec3(0, 0, -g)));
    const int m = sim.addMaterial(material(k, k, mu, 2600, 0.2));
    sim.addPlane("floor", Vec3::Zero(), Vec3::UnitZ(), wallMaterial(k, k, mu, 0.2));
    const int s = sim.addSphere(Vec3(0, 0, r + 1e-6), r, m);
    sim.setAutomaticTimeStep(0.2);
    sim.step(20000);
    sim.setSphereVelocity(s, Vec3(v0, 0, sim.velocities()[s].z()), Vec3::Zero());
    const double rollTime = 2 * v0 / (7 * mu * g);
    sim.step(static_cast<std::int64_t>(2 * rollTime / sim.timeStep()));
    EXPECT_NEAR(sim.velocities()[s].x() / (5.0 / 7.0 * v0), 1.0, 5e-3);
    EXPECT_NEAR(sim.angularVelocities()[s].y() * r / sim.velocities()[s].x(), 1.0, 5e-3); // rolling
}
