// Held spheres at rest among held spheres at rest (placeSleeper's bed while the cribs fill) are skipped
// by the steps: their rows and sums stay as they were. That is only right if a pass over them would
// repeat itself bit for bit, so the test runs the same scene with the skip and without it and asks for
// the same bits everywhere: every sphere's position, velocity, spin, force and torque, every pair's
// stored shear and force, the bond breaks and the energy ledger; while part of a settled bed is held and
// free spheres and a bond that breaks land on it (the rebuilds meanwhile keep the rows and forces of
// frozen spheres with nothing moving near them), and after the held part is let go again.
#include "SceneHelpers.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cstring>

using namespace bdem;
using namespace bdem::test;

namespace {

template <class T>
bool sameBits(const std::vector<T>& a, const std::vector<T>& b) {
    return a.size() == b.size() && (a.empty() || std::memcmp(a.data(), b.data(), a.size() * sizeof(T)) == 0);
}
bool sameBits(double a, double b) { return std::memcmp(&a, &b, sizeof a) == 0; }

struct Run {
    core::State held, released;  ///< while part of the bed is held, and after it is let go
    std::size_t frozenWhileHeld = 0;
    std::size_t rowsKept = 0; ///< the most rows a rebuild kept while the free spheres fell and bounced
    std::size_t heldSpheres = 0;
    core::EnergyLedger heldEnergy, releasedEnergy;
};

Run heldBed(bool skip, int threads, bool vectorKernel) {
    core::Simulation sim;
    sim.setSettings(settings(Vec3(0, 0, -9.81), 0.2, threads));
    sim.setVectorKernel(vectorKernel);
    sim.setHeldAtRestSkipped(skip);
    const double k = 2e5;
    const int m = sim.addMaterial(material(k, 0.8 * k, 0.5, 2600, 0.6));
    addBox(sim, Vec3(0, 0, 0), Vec3(0.08, 0.08, 0.3), wallMaterial(k, k, 0.5, 0.6));
    // a lattice of tangent pairs along x, the lower layers' pairs bonded (strong enough to hold): bonded
    // pairs among the held spheres
    std::mt19937_64 lattice(3);
    for (int layer = 0; layer < 5; ++layer)
        for (int row = 0; row < 7; ++row)
            for (int pair = 0; pair < 4; ++pair) {
                const Vec3 left(0.005 + 0.0196 * pair, 0.006 + 0.011 * row, 0.006 + 0.011 * layer);
                const double r1 = uniform(lattice, 0.0044, 0.0049), r2 = 0.0098 - r1;
                const int i = sim.addSphere(left, r1, m, Vec3(uniform(lattice, -0.05, 0.05), 0, 0));
                const int j = sim.addSphere(left + Vec3(0.0098, 0, 0), r2, m);
                if (layer < 3) sim.addBond(i, j, core::BondStrength{1e3, 1e3});
            }
    sim.setAutomaticTimeStep(0.5);
    sim.step(3000); // settled: contacts with shear springs loaded

    Run run;
    for (int s = 0; s < static_cast<int>(sim.sphereCount()); ++s)
        if (sim.positions()[s].z() < 0.04) {
            sim.setSphereDofs(s, core::FixAll);
            sim.setSphereVelocity(s, Vec3::Zero(), Vec3::Zero());
            ++run.heldSpheres;
        }
    // free spheres and a pair bonded weakly in shear, dropped onto the bed
    std::mt19937_64 rng(7);
    for (int c = 0; c < 12; ++c)
        sim.addSphere(Vec3(uniform(rng, 0.01, 0.07), uniform(rng, 0.01, 0.07), 0.075 + 0.01 * c), 0.004, m,
                      Vec3(uniform(rng, -0.3, 0.3), uniform(rng, -0.3, 0.3), -1.0));
    const int a = sim.addSphere(Vec3(0.04, 0.04, 0.1), 0.004, m, Vec3(0.2, 0, -2.0));
    const int b = sim.addSphere(Vec3(0.048, 0.04, 0.1), 0.004, m, Vec3(-0.2, 0, -2.0));
    sim.addBond(a, b, core::BondStrength{1e3, 0.05});
    for (int chunk = 0; chunk < 25; ++chunk) {
        sim.step(100);
        run.rowsKept = std::max(run.rowsKept, sim.rowsKeptAtLastRebuild());
    }
    run.frozenWhileHeld = sim.frozenSphereCount();
    sim.step(2500);
    run.held = sim.saveState();
    run.heldEnergy = sim.energy();

    for (int s = 0; s < static_cast<int>(sim.sphereCount()); ++s) sim.setSphereDofs(s, core::FreeDofs);
    sim.step(1500);
    run.released = sim.saveState();
    run.releasedEnergy = sim.energy();
    return run;
}

void expectSameBits(const core::State& a, const core::State& b, const std::string& when) {
    EXPECT_TRUE(sameBits(a.position, b.position)) << when << ": positions differ";
    EXPECT_TRUE(sameBits(a.velocity, b.velocity)) << when << ": velocities differ";
    EXPECT_TRUE(sameBits(a.spin, b.spin)) << when << ": spins differ";
    EXPECT_TRUE(sameBits(a.force, b.force)) << when << ": sphere forces differ";
    EXPECT_TRUE(sameBits(a.torque, b.torque)) << when << ": sphere torques differ";
    EXPECT_TRUE(sameBits(a.pairShear, b.pairShear)) << when << ": pair shear springs differ";
    EXPECT_TRUE(sameBits(a.pairForce, b.pairForce)) << when << ": pair forces differ";
    EXPECT_TRUE(sameBits(a.accFriction, b.accFriction)) << when << ": friction tallies differ";
    EXPECT_TRUE(sameBits(a.accDamping, b.accDamping)) << when << ": damping tallies differ";
    EXPECT_TRUE(sameBits(a.accBoundary, b.accBoundary)) << when << ": boundary work differs";
    EXPECT_EQ(a.breaks.size(), b.breaks.size()) << when;
}

void expectSameLedger(const core::EnergyLedger& a, const core::EnergyLedger& b, const std::string& when) {
    EXPECT_TRUE(sameBits(a.kinetic, b.kinetic)) << when;
    EXPECT_TRUE(sameBits(a.contactStrain, b.contactStrain)) << when;
    EXPECT_TRUE(sameBits(a.gravityPotential, b.gravityPotential)) << when;
}

void expectSkipChangesNothing(int threads, bool vectorKernel) {
    const Run skipped = heldBed(true, threads, vectorKernel);
    const Run stepped = heldBed(false, threads, vectorKernel);
    // the skip did happen, and not to every held sphere: some touch the floor, the walls or moving spheres
    EXPECT_GT(skipped.frozenWhileHeld, skipped.heldSpheres / 8);
    EXPECT_LT(skipped.frozenWhileHeld, skipped.heldSpheres);
    EXPECT_EQ(stepped.frozenWhileHeld, 0u);
    // and rebuilds while the free spheres moved kept frozen rows as they were
    EXPECT_GT(skipped.rowsKept, 0u);
    EXPECT_EQ(stepped.rowsKept, 0u);
    EXPECT_FALSE(skipped.held.breaks.empty()) << "the weak bond was meant to break on landing";
    expectSameBits(skipped.held, stepped.held, "while held");
    expectSameLedger(skipped.heldEnergy, stepped.heldEnergy, "while held");
    expectSameBits(skipped.released, stepped.released, "after the release");
    expectSameLedger(skipped.releasedEnergy, stepped.releasedEnergy, "after the release");
}

} // namespace

TEST(HeldAtRest, SkippingTheHeldBedChangesNoBitOnOneThread) { expectSkipChangesNothing(1, true); }

TEST(HeldAtRest, SkippingTheHeldBedChangesNoBitOnTwoThreads) { expectSkipChangesNothing(2, true); }

TEST(HeldAtRest, SkippingTheHeldBedChangesNoBitWithTheScalarLaw) { expectSkipChangesNothing(1, false); }

TEST(HeldAtRest, AHeldSphereAtRestKeepsItsShearSpringAsItWas) {
    // two held spheres pressed together and moved past each other until their contact slides, then
    // stopped: the stored spring, at its Coulomb limit and in the contact plane of the last moving step
    // (the spheres moved once more after it), must stay as it was to the bit however many passes read it;
    // projected into the plane of where they stopped and capped again, it would move
    core::Simulation sim;
    sim.setSettings(settings());
    sim.setHeldAtRestSkipped(false); // every pass reads the pair
    const double k = 1e5;
    const int m = sim.addMaterial(material(k, k, 0.05));
    const int a = sim.addSphere(Vec3(0, 0, 0), 0.005, m);
    const int b = sim.addSphere(Vec3(0.0081, 0.0031, 0.0042), 0.005, m);
    // held and moving past each other: the spring loads, the overlap stays
    for (int s : {a, b}) sim.setSphereDofs(s, core::FixAll);
    sim.setSphereVelocity(a, Vec3(0, 0.01, 0.002), Vec3::Zero());
    sim.setSphereVelocity(b, Vec3(0, -0.01, 0), Vec3::Zero());
    sim.setTimeStep(1e-6);
    sim.step(2000); // far enough to slide: the spring sits at its Coulomb limit
    for (int s : {a, b}) sim.setSphereVelocity(s, Vec3::Zero(), Vec3::Zero());
    Vec3 before;
    ASSERT_TRUE(sim.pairShearForce(a, b, before));
    ASSERT_GT(before.norm(), 0.0) << "the pair was meant to carry shear";
    sim.step(5000);
    Vec3 after;
    ASSERT_TRUE(sim.pairShearForce(a, b, after));
    EXPECT_TRUE(sameBits(before.x(), after.x()) && sameBits(before.y(), after.y()) && sameBits(before.z(), after.z()))
        << "before " << before.transpose() << ", after " << after.transpose();
}
