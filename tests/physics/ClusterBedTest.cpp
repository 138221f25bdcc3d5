// Bonded clusters at rest: a cluster on the floor must come to equilibrium under local damping, and an
// undamped cluster must keep its energy (the step is below the critical one for bonds too).
#include "SceneHelpers.h"

#include "bdem/ballast/Cluster.h"
#include "bdem/base/Random.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

using namespace bdem;
using namespace bdem::test;

namespace {
/// Clusters of the study's sizes and stiffness dropped a little above the floor.
void addClusters(core::Simulation& sim, int count, int spheres) {
    const int m = sim.addMaterial(material(1e8, 1e8, 0.5, 2600));
    sim.addPlane("floor", Vec3::Zero(), Vec3::UnitZ(), wallMaterial(1e9, 1e9, 0.5));
    Random rng(4);
    for (int c = 0; c < count; ++c) {
        ballast::ClusterTemplate t = ballast::growCluster(spheres, rng);
        ballast::scaleToSieveSize(t, 0.04);
        const Vec3 at(0.1 * c, 0, t.boundingRadius() + 0.002);
        const int first = static_cast<int>(sim.sphereCount());
        for (const Vec3& x : t.centres) sim.addSphere(at + x, t.radius, m, Vec3::Zero(), c);
        for (const auto& [a, b] : t.bonds) sim.addBond(first + a, first + b, core::BondStrength{1e30, 1e30});
    }
}
} // namespace

TEST(ClusterBed, AClusterOnTheFloorComesToRest) {
    core::Simulation sim;
    sim.setSettings(settings(Vec3(0, 0, -9.81), 0.7, 1));
    addClusters(sim, 1, 10);
    sim.setAutomaticTimeStep(0.5);
    // an irregular particle may rock onto a stable face first: allow a second of simulated time
    double ratio = INFINITY;
    while (sim.time() < 1.0 && !(ratio < 1e-3)) {
        sim.step(5000);
        ratio = sim.particleUnbalancedForceRatio();
    }
    std::printf("bonded clusters at rest after %.3f s: particle ratio %.2e, sphere ratio %.2e\n", sim.time(), ratio,
                sim.unbalancedForceRatio());
    EXPECT_LT(ratio, 1e-3);
    EXPECT_LT(sim.energy().kinetic, 1e-9);
}

TEST(ClusterBed, AnUndampedBondedClusterKeepsItsEnergy) {
    core::Simulation sim;
    sim.setSettings(settings(Vec3(0, 0, -9.81), 0.0, 1));
    addClusters(sim, 1, 20);
    sim.setAutomaticTimeStep(0.5);
    sim.step(50000);
    const core::EnergyLedger e = sim.energy();
    const double scale = std::abs(e.initialTotal) + std::abs(e.gravityPotential) + e.frictionDissipated + e.kinetic;
    EXPECT_LT(std::abs(e.residual()), 1e-3 * scale) << "residual " << e.residual() << " of " << scale;
}

TEST(ClusterBed, RigidParticlesOnTheFloorComeToRest) {
    core::Simulation sim;
    sim.setSettings(settings(Vec3(0, 0, -9.81), 0.7, 1));
    const int m = sim.addMaterial(material(1e8, 1e8, 0.5, 2600));
    sim.addPlane("floor", Vec3::Zero(), Vec3::UnitZ(), wallMaterial(1e9, 1e9, 0.5));
    Random rng(4);
    for (int c = 0; c < 1; ++c) {
        ballast::ClusterTemplate t = ballast::growCluster(10, rng);
        ballast::scaleToSieveSize(t, 0.04);
        const Vec3 at(0.1 * c, 0, t.boundingRadius() + 0.002);
        std::vector<Vec3> centres;
        for (const Vec3& x : t.centres) centres.push_back(at + x);
        sim.addClump(centres, std::vector<double>(centres.size(), t.radius), m, nullptr, c);
    }
    sim.setAutomaticTimeStep(0.5);
    double ratio = INFINITY;
    while (sim.time() < 1.0 && !(ratio < 1e-3)) {
        sim.step(5000);
        ratio = sim.particleUnbalancedForceRatio();
    }
    EXPECT_LT(ratio, 1e-3);
    EXPECT_LT(sim.energy().kinetic, 1e-9);
}
