// The linked-cell Verlet list must hold exactly the pairs an O(N^2) search finds, at every rebuild, and
// every touching pair in between.
#include "SceneHelpers.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <set>

using namespace bdem;
using namespace bdem::test;

namespace {
std::set<std::pair<int, int>> bruteForce(const std::vector<Vec3>& x, const std::vector<double>& r, double skin) {
    std::set<std::pair<int, int>> pairs;
    for (std::size_t i = 0; i < x.size(); ++i)
        for (std::size_t j = i + 1; j < x.size(); ++j)
            if ((x[j] - x[i]).norm() < r[i] + r[j] + skin) pairs.emplace(static_cast<int>(i), static_cast<int>(j));
    return pairs;
}
} // namespace

TEST(NeighbourSearch, MatchesAllPairsSearchOnRandomPolydisperseSets) {
    for (std::uint64_t seed : {1u, 2u, 3u}) {
        core::Simulation sim;
        sim.setSettings(settings());
        const int m = sim.addMaterial(material(1e6, 1e6, 0.3));
        std::mt19937_64 rng(seed);
        for (int k = 0; k < 400; ++k)
            sim.addSphere(Vec3(uniform(rng, 0, 0.5), uniform(rng, 0, 0.4), uniform(rng, 0, 0.3)),
                          uniform(rng, 0.002, 0.03), m);
        sim.setTimeStep(1e-9, true);
        const auto listed = sim.candidatePairs();
        const std::set<std::pair<int, int>> found(listed.begin(), listed.end());
        EXPECT_EQ(found.size(), listed.size()) << "duplicate pairs";
        EXPECT_EQ(found, bruteForce(sim.positions(), sim.radii(), sim.skin())) << "seed " << seed;
        EXPECT_TRUE(std::is_sorted(listed.begin(), listed.end()));
    }
}

TEST(NeighbourSearch, StaysCompleteThroughMotionAndRebuilds) {
    core::Simulation sim;
    core::Settings s = settings();
    s.neighbourSkin = 0.004;
    sim.setSettings(s);
    const int m = sim.addMaterial(material(1e5, 1e5, 0.0));
    addBox(sim, Vec3(-0.05, -0.05, -0.05), Vec3(0.35, 0.35, 0.35), wallMaterial(1e5, 1e5, 0.0));
    addLattice(sim, m, 8, 8, 8, Vec3::Zero(), 0.04, 0.005, 0.015, 0.004, 2.0, 7);
    sim.setAutomaticTimeStep(0.5);
    const std::int64_t initialBuilds = sim.neighbourBuilds();
    int checkedRebuilds = 0;
    for (int step = 0; step < 3000; ++step) {
        const std::vector<Vec3> before = sim.positions();
        const std::int64_t builds = sim.neighbourBuilds();
        sim.step(1);
        const auto listed = sim.candidatePairs();
        const std::set<std::pair<int, int>> found(listed.begin(), listed.end());
        if (sim.neighbourBuilds() != builds) {
            ASSERT_EQ(found, bruteForce(before, sim.radii(), sim.skin())) << "after the rebuild in step " << step;
            ++checkedRebuilds;
        }
        // between rebuilds every touching pair must already be a candidate
        for (const auto& pair : bruteForce(sim.positions(), sim.radii(), 0.0))
            ASSERT_TRUE(found.count(pair)) << "touching pair " << pair.first << "-" << pair.second
                                           << " missing at step " << step;
    }
    EXPECT_GT(sim.neighbourBuilds() - initialBuilds, 5);
    EXPECT_GT(checkedRebuilds, 5);
}

TEST(NeighbourSearch, MembersOfOneClumpAreNeverCandidates) {
    core::Simulation sim;
    core::Settings s = settings();
    s.neighbourSkin = 0.01; // every member is then within reach of the loose sphere, and of each other
    sim.setSettings(s);
    const int m = sim.addMaterial(material(1e6, 1e6, 0.3));
    sim.addClump({Vec3(0, 0, 0), Vec3(0.015, 0, 0), Vec3(0.03, 0, 0)}, {0.01, 0.01, 0.01}, m);
    const int loose = sim.addSphere(Vec3(0.015, 0.021, 0), 0.01, m);
    sim.setTimeStep(1e-7, true);
    for (const auto& [i, j] : sim.candidatePairs()) {
        EXPECT_TRUE(i == loose || j == loose) << i << "-" << j;
    }
    EXPECT_EQ(sim.candidatePairs().size(), 3u);
}
