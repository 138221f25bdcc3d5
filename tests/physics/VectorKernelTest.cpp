// The pair law on vector lanes (libs/core/src/LawLanes.h) against the same law one pair at a time:
// every lane does the scalar law's operations in its order, so the two kernels must give the same bits,
// not merely close numbers, on scenes that use every branch of the law (sliding and sticking contacts,
// contacts that open, bonds that hold and bonds that break in tension and shear, dashpots, the energy
// tallies, a periodic axis) at one and two threads.
#include "SceneHelpers.h"

#include <gtest/gtest.h>

#include <cstring>

using namespace bdem;
using namespace bdem::test;

namespace {

struct Outcome {
    std::vector<Vec3> x, v, w;
    std::vector<core::BondBreak> breaks;
    core::EnergyLedger energy;
};

bool sameBits(const std::vector<Vec3>& a, const std::vector<Vec3>& b) {
    return a.size() == b.size() && std::memcmp(a.data(), b.data(), a.size() * sizeof(Vec3)) == 0;
}
bool sameBits(double a, double b) { return std::memcmp(&a, &b, sizeof a) == 0; }

Outcome outcomeOf(core::Simulation& sim, int steps) {
    sim.step(steps);
    return {sim.positions(), sim.velocities(), sim.angularVelocities(), sim.bondBreaks(), sim.energy()};
}

/// The determinism test's scene (bonds that break on landing, friction, dashpots, plane and mesh
/// walls, a clump), with the energy ledger on.
Outcome everyFeature(bool vector, int threads, int steps, bool avx2 = true) {
    core::Simulation sim;
    buildEveryFeatureScene(sim, threads);
    sim.setVectorKernel(vector, avx2);
    sim.setAutomaticTimeStep(0.5);
    return outcomeOf(sim, steps);
}

/// A gas of spheres and bonded chains between walls in x and z, periodic in y, with dashpots and
/// friction: pairs across the period, chains that straddle it and stretch until bonds break.
Outcome periodicGas(bool vector, int threads, int steps, bool avx2 = true) {
    core::Simulation sim;
    core::Settings s = settings(Vec3(0, 0, -9.81), 0.0, threads);
    s.periodicAxis = 1;
    s.periodicOrigin = 0.0;
    s.periodicLength = 0.08;
    sim.setSettings(s);
    sim.setVectorKernel(vector, avx2);
    const double k = 1e6;
    const int m = sim.addMaterial(material(k, 0.7 * k, 0.4, 2600, 0.5));
    const core::WallMaterial wall = wallMaterial(k, k, 0.4, 0.5);
    sim.addPlane("floor", Vec3(0, 0, 0), Vec3::UnitZ(), wall);
    sim.addPlane("left", Vec3(0, 0, 0), Vec3::UnitX(), wall);
    sim.addPlane("right", Vec3(0.06, 0, 0), -Vec3::UnitX(), wall);
    addLattice(sim, m, 5, 6, 4, Vec3(0.006, 0.004, 0.006), 0.0125, 0.004, 0.0058, 0.0008, 0.6, 11);
    std::mt19937_64 rng(5);
    for (int c = 0; c < 6; ++c) {
        // chains of three across the period's end, falling onto the gas and spinning
        const Vec3 start(uniform(rng, 0.008, 0.05), 0.074, 0.07 + 0.012 * c);
        int previous = -1;
        for (int s3 = 0; s3 < 3; ++s3) {
            // every other chain is pulled apart along its length from the start
            const double pull = c % 2 == 0 ? 0.05 * (s3 - 1) : 0.0;
            const int sphere = sim.addSphere(start + Vec3(0, 0.008 * s3, 0), 0.004, m,
                                             Vec3(uniform(rng, -0.5, 0.5), uniform(rng, -0.5, 0.5) + pull, -1.5), 50 + c);
            // the pulled chains are weak in tension, the others in shear
            if (previous >= 0) sim.addBond(previous, sphere, c % 2 == 0 ? core::BondStrength{0.2, 50.0} : core::BondStrength{50.0, 0.2});
            previous = sphere;
        }
    }
    sim.setAutomaticTimeStep(0.5);
    return outcomeOf(sim, steps);
}

void expectSameBits(const Outcome& a, const Outcome& b, const std::string& what) {
    EXPECT_TRUE(sameBits(a.x, b.x)) << what << ": positions differ";
    EXPECT_TRUE(sameBits(a.v, b.v)) << what << ": velocities differ";
    EXPECT_TRUE(sameBits(a.w, b.w)) << what << ": spins differ";
    ASSERT_EQ(a.breaks.size(), b.breaks.size()) << what;
    for (std::size_t k = 0; k < a.breaks.size(); ++k) {
        EXPECT_EQ(a.breaks[k].bond, b.breaks[k].bond) << what;
        EXPECT_EQ(a.breaks[k].step, b.breaks[k].step) << what;
        EXPECT_EQ(a.breaks[k].mode, b.breaks[k].mode) << what;
    }
    EXPECT_TRUE(sameBits(a.energy.frictionDissipated, b.energy.frictionDissipated)) << what << ": friction loss differs";
    EXPECT_TRUE(sameBits(a.energy.dashpotDissipated, b.energy.dashpotDissipated)) << what << ": dashpot loss differs";
    EXPECT_TRUE(sameBits(a.energy.bondBreakReleased, b.energy.bondBreakReleased)) << what << ": bond-break energy differs";
    EXPECT_TRUE(sameBits(a.energy.contactStrain, b.energy.contactStrain)) << what << ": strain differs";
}

/// The scene must exercise what the comparison is about, or equal bits would prove nothing.
int breaksIn(const Outcome& o, core::BondState mode) {
    int count = 0;
    for (const core::BondBreak& b : o.breaks) count += b.mode == mode ? 1 : 0;
    return count;
}
void expectEveryBranchUsed(const Outcome& o) {
    EXPECT_GT(breaksIn(o, core::BondState::BrokenShear) + breaksIn(o, core::BondState::BrokenTension), 0) << "no bond broke";
    EXPECT_GT(o.energy.frictionDissipated, 0.0) << "nothing slid";
    EXPECT_GT(o.energy.dashpotDissipated, 0.0) << "no dashpot worked";
}

} // namespace

TEST(VectorKernel, SameBitsAsThePairAtATimeLawOnEveryFeature) {
    const int steps = 8000;
    const Outcome scalar = everyFeature(false, 1, steps);
    expectEveryBranchUsed(scalar);
    EXPECT_GT(breaksIn(scalar, core::BondState::BrokenShear), 0) << "no bond broke in shear";
    expectSameBits(scalar, everyFeature(true, 1, steps), "vector lanes, 1 thread");
    expectSameBits(scalar, everyFeature(true, 2, steps), "vector lanes, 2 threads");
    expectSameBits(scalar, everyFeature(true, 1, steps, false), "vector lanes without AVX2");
}

TEST(VectorKernel, SameBitsAsThePairAtATimeLawAcrossAPeriodicAxis) {
    const int steps = 6000;
    const Outcome scalar = periodicGas(false, 1, steps);
    expectEveryBranchUsed(scalar);
    EXPECT_GT(breaksIn(scalar, core::BondState::BrokenTension), 0) << "no bond broke in tension; " << scalar.breaks.size() << " broke, of 12";
    expectSameBits(scalar, periodicGas(true, 1, steps), "vector lanes, 1 thread");
    expectSameBits(scalar, periodicGas(true, 2, steps), "vector lanes, 2 threads");
    expectSameBits(scalar, periodicGas(true, 1, steps, false), "vector lanes without AVX2");
}

TEST(VectorKernel, TheComparisonSeesADifferenceOfOneStep) {
    // guards the tests above against comparing something that never changes
    const Outcome a = everyFeature(true, 1, 300), b = everyFeature(false, 1, 301);
    EXPECT_FALSE(sameBits(a.x, b.x));
}
