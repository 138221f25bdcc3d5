// Same input, same numbers: bit-identical state for 1, 2 and 4 threads on a scene that uses every
// feature at once (bonds that break, friction, dashpots, damping, plane and mesh walls, a clump).
#include "SceneHelpers.h"

#include <gtest/gtest.h>

#include <cstring>

using namespace bdem;
using namespace bdem::test;

namespace {
struct Snapshot {
    std::vector<Vec3> x, v, w;
    Vec3 clumpX, clumpV;
    Eigen::Vector4d clumpQ;
    std::vector<core::BondBreak> breaks;
};

Snapshot run(int threads, int steps) {
    core::Simulation sim;
    core::Settings s = settings(Vec3(0, 0, -9.81), 0.1, threads);
    sim.setSettings(s);
    const double k = 1e6;
    const int m = sim.addMaterial(material(k, k, 0.5, 2600, 0.6));
    addBox(sim, Vec3(-0.02, -0.02, -0.02), Vec3(0.2, 0.2, 0.5), wallMaterial(k, k, 0.4, 0.6));
    // a sloping mesh facet pair across the floor
    sim.addMesh("ramp", {{Vec3(-0.02, -0.02, 0.0), Vec3(0.2, -0.02, 0.03), Vec3(0.2, 0.2, 0.03)},
                         {Vec3(-0.02, -0.02, 0.0), Vec3(0.2, 0.2, 0.03), Vec3(-0.02, 0.2, 0.0)}},
                wallMaterial(k, k, 0.4, 0.6));
    addLattice(sim, m, 6, 6, 5, Vec3(0.01, 0.01, 0.05), 0.03, 0.008, 0.011, 0.002, 0.3, 5);
    // bonded dumbbells that will hit the floor hard enough to break some bonds
    std::mt19937_64 rng(9);
    for (int d = 0; d < 20; ++d) {
        const Vec3 c(uniform(rng, 0.02, 0.16), uniform(rng, 0.02, 0.16), 0.25 + 0.012 * d);
        const int a = sim.addSphere(c, 0.005, m, Vec3(0, 0, -1.0));
        const int b = sim.addSphere(c + Vec3(0.01, 0, 0), 0.005, m, Vec3(0, 0, -1.0), 100 + d);
        sim.addBond(a, b, core::BondStrength{0.5, 0.5});
    }
    const int clump = sim.addClump({Vec3(0.05, 0.1, 0.45), Vec3(0.08, 0.1, 0.45), Vec3(0.11, 0.1, 0.46)},
                                   {0.012, 0.012, 0.01}, m);
    sim.setAutomaticTimeStep(0.5);
    sim.step(steps);
    Snapshot snap;
    snap.x = sim.positions();
    snap.v = sim.velocities();
    snap.w = sim.angularVelocities();
    snap.clumpX = sim.clumpPosition(clump);
    snap.clumpV = sim.clumpVelocity(clump);
    snap.clumpQ = sim.clumpOrientation(clump).coeffs();
    snap.breaks = sim.bondBreaks();
    return snap;
}

bool sameBits(const std::vector<Vec3>& a, const std::vector<Vec3>& b) {
    return a.size() == b.size() && std::memcmp(a.data(), b.data(), a.size() * sizeof(Vec3)) == 0;
}
} // namespace

TEST(Determinism, BitIdenticalForOneTwoAndFourThreads) {
    const int steps = 10000;
    const Snapshot reference = run(1, steps);
    ASSERT_FALSE(reference.breaks.empty()) << "the scene should break some bonds";
    for (int threads : {2, 4}) {
        const Snapshot other = run(threads, steps);
        EXPECT_TRUE(sameBits(reference.x, other.x)) << threads << " threads: positions differ";
        EXPECT_TRUE(sameBits(reference.v, other.v)) << threads << " threads: velocities differ";
        EXPECT_TRUE(sameBits(reference.w, other.w)) << threads << " threads: spins differ";
        EXPECT_EQ(std::memcmp(reference.clumpX.data(), other.clumpX.data(), sizeof(Vec3)), 0);
        EXPECT_EQ(std::memcmp(reference.clumpV.data(), other.clumpV.data(), sizeof(Vec3)), 0);
        EXPECT_EQ(std::memcmp(reference.clumpQ.data(), other.clumpQ.data(), 4 * sizeof(double)), 0);
        ASSERT_EQ(reference.breaks.size(), other.breaks.size());
        for (std::size_t b = 0; b < reference.breaks.size(); ++b) {
            EXPECT_EQ(reference.breaks[b].bond, other.breaks[b].bond);
            EXPECT_EQ(reference.breaks[b].step, other.breaks[b].step);
        }
    }
}

TEST(Determinism, ADifferentSceneGivesDifferentBits) {
    // guards the test above against comparing something that never changes
    const Snapshot a = run(1, 200), b = run(1, 201);
    EXPECT_FALSE(sameBits(a.x, b.x));
}
