// Head-on impacts: contact duration and restitution of the linear spring(-dashpot).
#include "SceneHelpers.h"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

using namespace bdem;
using namespace bdem::test;

namespace {
struct Impact {
    double duration = 0;
    double restitution = 0;
};

Impact collideTwoSpheres(double restitution) {
    core::Simulation sim;
    sim.setSettings(settings());
    const double k = 1e7, r = 0.01, v = 0.5;
    const int m = sim.addMaterial(material(k, k, 0.5, 2600, restitution));
    const int a = sim.addSphere(Vec3(0, 0, 0), r, m, Vec3(v, 0, 0));
    const int b = sim.addSphere(Vec3(2 * r + 1e-4, 0, 0), r, m, Vec3(-v, 0, 0));
    sim.setTimeStep(0.02 * sim.criticalTimeStep());
    bool touching = false;
    double start = 0;
    Impact out;
    for (int step = 0; step < 2000000; ++step) {
        sim.step(1);
        const bool now = sim.pairForce(a, b).norm() > 0;
        if (now && !touching) start = sim.time() - sim.timeStep();
        if (!now && touching) {
            out.duration = sim.time() - sim.timeStep() - start;
            break;
        }
        touching = now;
    }
    out.restitution = (sim.velocities()[b].x() - sim.velocities()[a].x()) / (2 * v);
    return out;
}
} // namespace

TEST(Collision, ElasticHeadOnImpact) {
    const double k = 1e7, r = 0.01;
    const double m = 2600 * 4.0 / 3.0 * std::numbers::pi * r * r * r;
    const Impact impact = collideTwoSpheres(1.0);
    const double expected = std::numbers::pi * std::sqrt(0.5 * m / k); // pi sqrt(m_eff / k)
    EXPECT_NEAR(impact.duration / expected, 1.0, 0.01);
    EXPECT_NEAR(impact.restitution, 1.0, 1e-3);
}

TEST(Collision, DashpotGivesTheRequestedRestitution) {
    for (double e : {0.3, 0.5, 0.8}) {
        const Impact impact = collideTwoSpheres(e);
        EXPECT_NEAR(impact.restitution / e, 1.0, 0.01) << "e = " << e;
    }
}

TEST(Collision, DashpotAgainstAWallUsesTheSphereMass) {
    core::Simulation sim;
    sim.setSettings(settings());
    const double k = 1e7, r = 0.01, v = 0.5, e = 0.5;
    const int m = sim.addMaterial(material(k, k, 0.5, 2600, e));
    sim.addPlane("floor", Vec3::Zero(), Vec3::UnitZ(), wallMaterial(k, k, 0.5, e));
    const int s = sim.addSphere(Vec3(0, 0, r + 1e-4), r, m, Vec3(0, 0, -v));
    sim.setTimeStep(0.02 * sim.criticalTimeStep());
    sim.step(static_cast<std::int64_t>(0.002 / sim.timeStep()));
    EXPECT_NEAR(sim.velocities()[s].z() / (e * v), 1.0, 0.01);
}
