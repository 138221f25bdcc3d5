// Energy in a dense, undamped packing: conserved without friction; with friction, the ledger balances.
#include "SceneHelpers.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

using namespace bdem;
using namespace bdem::test;

namespace {
void buildPacking(core::Simulation& sim, double mu) {
    sim.setSettings(settings(Vec3(0, 0, -9.81)));
    const double k = 1e6;
    const int m = sim.addMaterial(material(k, k, mu));
    addBox(sim, Vec3(-0.012, -0.012, -0.012), Vec3(0.132, 0.132, 0.4), wallMaterial(k, k, mu));
    // 7 x 7 x 7 spheres, radii 0.0097 to 0.01, at spacing 0.02 with jitter: a dense lattice that
    // collapses under gravity into a packing
    addLattice(sim, m, 7, 7, 7, Vec3::Zero(), 0.02, 0.0097, 0.01, 0.0001, 0.05, 11);
    sim.setAutomaticTimeStep(0.25);
}
} // namespace

TEST(Conservation, UndampedFrictionlessPackingConservesEnergy) {
    core::Simulation sim;
    buildPacking(sim, 0.0);
    const core::EnergyLedger start = sim.energy();
    // the energy that moves about in the packing: kinetic plus stored, and the potential it can release
    const double scale = start.kinetic + start.contactStrain + 343 * sim.sphereMass(0) * 9.81 * 0.02;
    double worst = 0;
    for (int block = 0; block < 100; ++block) {
        sim.step(1000);
        worst = std::max(worst, std::abs(sim.energy().mechanical() - start.mechanical()) / scale);
    }
    std::printf("[ measured ] frictionless packing, 343 spheres, 100000 steps: worst energy drift %.3e of the "
                "exchanged energy %.3e J\n", worst, scale);
    EXPECT_EQ(sim.stepCount(), 100000);
    EXPECT_LT(worst, 1e-3);
    EXPECT_GT(sim.neighbourBuilds(), 1); // it did move
}

TEST(Conservation, FrictionalPackingBalancesTheLedger) {
    core::Simulation sim;
    buildPacking(sim, 0.5);
    const core::EnergyLedger start = sim.energy();
    const double scale = start.kinetic + start.contactStrain + 343 * sim.sphereMass(0) * 9.81 * 0.02;
    sim.step(50000);
    const core::EnergyLedger end = sim.energy();
    std::printf("[ measured ] frictional packing: friction loss %.3e J, residual %.3e J (%.2e of scale)\n",
                end.frictionDissipated, end.residual(), std::abs(end.residual()) / scale);
    EXPECT_GT(end.frictionDissipated, 1e-3 * scale); // friction did work
    EXPECT_LT(std::abs(end.residual()) / scale, 2e-2);
}

TEST(Conservation, ABodyAddedAfterTheLedgerStartedIsInItsBalance) {
    // asking for the critical step readies the scene and starts the ledger; a clump and a sphere added
    // after it, high above the packing, bring potential energy the balance had not seen
    core::Simulation sim;
    sim.setSettings(settings(Vec3(0, 0, -9.81), 0.3));
    const double k = 1e6;
    const int m = sim.addMaterial(material(k, k, 0.5));
    sim.addPlane("floor", Vec3::Zero(), Vec3::UnitZ(), wallMaterial(k, k, 0.5));
    sim.addSphere(Vec3(0, 0, 0.01), 0.01, m);
    sim.setTimeStep(0.2 * sim.criticalTimeStep());
    const int clump = sim.addClump({Vec3(0.1, 0, 1.0), Vec3(0.115, 0, 1.0)}, {0.01, 0.01}, m);
    const int sphere = sim.addSphere(Vec3(0.3, 0, 2.0), 0.01, m);
    sim.step(2000); // both fall freely under the damping; the guard checks the balance as they do
    const core::EnergyLedger e = sim.energy();
    const double fallen = sim.clumpMass(clump) * 9.81 * (1.0 - sim.clumpPosition(clump).z()) +
                          sim.sphereMass(sphere) * 9.81 * (2.0 - sim.positions()[sphere].z());
    ASSERT_GT(fallen, 0.0);
    // without them in it the residual is their whole potential energy, about 0.43 J
    EXPECT_LT(std::abs(e.residual()), 1e-2 * fallen) << "the added bodies' energy is missing from the balance";
}
