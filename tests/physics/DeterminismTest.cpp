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
    const int clump = buildEveryFeatureScene(sim, threads);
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
