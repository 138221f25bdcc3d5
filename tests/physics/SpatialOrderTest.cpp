// Renumbering a state in space order (core::spatialOrder): the same bodies, bonds and break records
// under new numbers, each body kept whole, neighbours near in memory, and the same motion afterwards.
#include "SceneHelpers.h"

#include "bdem/core/State.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <numeric>

using namespace bdem;
using namespace bdem::test;

namespace {

/// A bed in the worst order for the caches: free spheres at random places, three-sphere clumps and
/// three-sphere bonded clusters (consecutive free spheres of one group), added in random order; bonded
/// pairs that hit the floor and break. Stepped, then taken without its neighbour tables.
core::State shuffledBed() {
    core::Simulation sim;
    sim.setSettings(settings(Vec3(0, 0, -9.81), 0.1));
    const double k = 1e6;
    const int m = sim.addMaterial(material(k, k, 0.5, 2600, 0.6));
    addBox(sim, Vec3(0, 0, 0), Vec3(0.4, 0.4, 0.6), wallMaterial(k, k, 0.4, 0.6));
    std::vector<Vec3> sites;
    for (int z = 0; z < 8; ++z)
        for (int y = 0; y < 8; ++y)
            for (int x = 0; x < 8; ++x) sites.push_back(Vec3(0.03 + 0.045 * x, 0.03 + 0.045 * y, 0.03 + 0.045 * z));
    std::mt19937_64 rng(3);
    for (std::size_t s = sites.size() - 1; s > 0; --s) std::swap(sites[s], sites[rng() % (s + 1)]);
    int group = 0;
    for (std::size_t s = 0; s < sites.size(); ++s) {
        const Vec3 c = sites[s];
        switch (s % 3) {
        case 0: sim.addSphere(c, 0.01 + 0.002 * uniform(rng, 0, 1), m, Vec3(uniform(rng, -0.1, 0.1), 0, -0.5)); break;
        case 1:
            sim.addClump({c, c + Vec3(0.012, 0, 0), c + Vec3(0, 0.012, 0.004)}, {0.008, 0.008, 0.007}, m, nullptr, group++);
            break;
        default: {
            const int first = sim.addSphere(c, 0.006, m, Vec3(0, 0, -1.5), group);
            for (int b = 1; b < 3; ++b) {
                sim.addSphere(c + Vec3(0.012 * b, 0, 0), 0.006, m, Vec3(0, 0, -1.5), group);
                sim.addBond(first + b - 1, first + b, core::BondStrength{0.3, 0.3});
            }
            ++group;
        }
        }
    }
    sim.setAutomaticTimeStep(0.5);
    sim.step(6000);
    core::State state = sim.saveState();
    state.prepared = false;
    return state;
}

/// Mean |i - j| over the pairs of spheres closer than `reach` between their surfaces.
double meanIndexDistance(const core::State& s, double reach) {
    double sum = 0;
    std::size_t pairs = 0;
    for (std::size_t i = 0; i < s.radius.size(); ++i)
        for (std::size_t j = i + 1; j < s.radius.size(); ++j)
            if ((s.position[i] - s.position[j]).norm() < s.radius[i] + s.radius[j] + reach) {
                sum += static_cast<double>(j - i);
                ++pairs;
            }
    return sum / static_cast<double>(pairs);
}

} // namespace

TEST(SpatialOrder, KeepsEveryBodyBondAndBreakUnderNewNumbers) {
    const core::State before = shuffledBed();
    ASSERT_GT(before.breaks.size(), 0u) << "the scene must break bonds for the records to be checked";
    core::State after = before;
    const std::vector<std::int32_t> order = core::spatialOrder(after);

    ASSERT_EQ(order.size(), before.radius.size());
    std::vector<std::int32_t> sorted = order;
    std::sort(sorted.begin(), sorted.end());
    std::vector<std::int32_t> identity(order.size());
    std::iota(identity.begin(), identity.end(), 0);
    ASSERT_EQ(sorted, identity) << "not a permutation";
    EXPECT_NE(order, identity) << "a shuffled bed must be renumbered";
    std::vector<std::int32_t> newIndex(order.size());
    for (std::size_t k = 0; k < order.size(); ++k) newIndex[static_cast<std::size_t>(order[k])] = static_cast<std::int32_t>(k);

    for (std::size_t k = 0; k < order.size(); ++k) {
        const std::size_t old = static_cast<std::size_t>(order[k]);
        EXPECT_EQ(after.position[k], before.position[old]);
        EXPECT_EQ(after.velocity[k], before.velocity[old]);
        EXPECT_EQ(after.radius[k], before.radius[old]);
        EXPECT_EQ(after.mass[k], before.mass[old]);
        EXPECT_EQ(after.group[k], before.group[old]);
        EXPECT_EQ(after.memberOffset[k], before.memberOffset[old]);
        EXPECT_EQ(after.accFriction[k], before.accFriction[old]);
    }
    // each clump: its members one run in their old order, its own rows with it
    ASSERT_EQ(after.clumpMass.size(), before.clumpMass.size());
    for (std::size_t c = 0; c < after.clumpMass.size(); ++c) {
        const std::int32_t oldFirst = order[static_cast<std::size_t>(after.clumpBegin[c])];
        const std::int32_t oldClump = before.clump[static_cast<std::size_t>(oldFirst)];
        EXPECT_EQ(after.clumpPosition[c], before.clumpPosition[static_cast<std::size_t>(oldClump)]);
        EXPECT_EQ(after.clumpOrientation[c].coeffs(), before.clumpOrientation[static_cast<std::size_t>(oldClump)].coeffs());
        EXPECT_EQ(after.clumpEnd[c] - after.clumpBegin[c], before.clumpEnd[oldClump] - before.clumpBegin[oldClump]);
        for (int m = after.clumpBegin[c]; m < after.clumpEnd[c]; ++m) {
            EXPECT_EQ(after.clump[m], static_cast<std::int32_t>(c));
            EXPECT_EQ(order[m], oldFirst + (m - after.clumpBegin[c]));
        }
    }
    // each bonded cluster is still a run of consecutive spheres of its group
    for (std::size_t k = 1; k + 1 < after.radius.size(); ++k) {
        if (after.clump[k] >= 0 || after.group[k] < 0 || after.group[k - 1] == after.group[k]) continue;
        for (std::size_t m = k + 1; m < after.radius.size() && after.group[m] == after.group[k]; ++m)
            EXPECT_EQ(order[m], order[m - 1] + 1);
    }
    ASSERT_EQ(after.bonds.size(), before.bonds.size());
    for (std::size_t b = 0; b < after.bonds.size(); ++b) {
        const core::Bond& was = before.bonds[b];
        const core::Bond& is = after.bonds[b];
        EXPECT_LT(is.i, is.j);
        EXPECT_EQ(std::minmax(is.i, is.j), std::minmax(newIndex[was.i], newIndex[was.j]));
        EXPECT_EQ(is.state, was.state);
    }
    ASSERT_EQ(after.breaks.size(), before.breaks.size());
    for (std::size_t r = 0; r < after.breaks.size(); ++r) {
        EXPECT_EQ(after.breaks[r].sphereI, newIndex[before.breaks[r].sphereI]);
        EXPECT_EQ(after.breaks[r].sphereJ, newIndex[before.breaks[r].sphereJ]);
        EXPECT_EQ(after.breaks[r].bond, before.breaks[r].bond);
    }
    EXPECT_NO_THROW(core::validateState(after));

    // neighbours near in memory: the bed was placed in random order
    const double shuffled = meanIndexDistance(before, 0.005), ordered = meanIndexDistance(after, 0.005);
    EXPECT_LT(ordered, 0.25 * shuffled) << "mean index distance of neighbours " << ordered << " against " << shuffled;

    // a function of the state alone
    core::State again = before;
    EXPECT_EQ(core::spatialOrder(again), order);
}

TEST(SpatialOrder, ARenumberedBedMovesAsItDid) {
    const core::State before = shuffledBed();
    core::State after = before;
    const std::vector<std::int32_t> order = core::spatialOrder(after);
    core::Simulation original, renumbered;
    original.loadState(before);
    renumbered.loadState(after);
    const std::int64_t breaksBefore = static_cast<std::int64_t>(before.breaks.size());
    original.step(500);
    renumbered.step(500);
    // The pair forces add up in another order, so the two runs agree to rounding, not always to the bit.
    // A falling, colliding bed amplifies rounding (measured here: 0 after 100 steps, 7e-7 m after 1000,
    // 2 mm after 3000), so the comparison is made before chaos takes over.
    double worst = 0;
    for (std::size_t k = 0; k < order.size(); ++k)
        worst = std::max(worst, (renumbered.positions()[k] - original.positions()[static_cast<std::size_t>(order[k])]).norm());
    EXPECT_LT(worst, 1e-12) << "largest difference in position after 500 steps [m]";
    EXPECT_EQ(renumbered.bondBreaks().size(), original.bondBreaks().size());
    EXPECT_GE(static_cast<std::int64_t>(original.bondBreaks().size()), breaksBefore);
    EXPECT_NEAR(renumbered.energy().kinetic, original.energy().kinetic, 1e-9 * original.energy().kinetic);
}

TEST(SpatialOrder, RefusesAStateWithNeighbourTables) {
    core::State state = shuffledBed();
    state.prepared = true;
    EXPECT_THROW(core::spatialOrder(state), std::logic_error);
}

TEST(SpatialOrder, DropsTheStaleTablesOfAnUnpreparedState) {
    core::State state = shuffledBed(); // saved mid-run, then marked unprepared: its tables are of the old numbers
    ASSERT_FALSE(state.pairJ.empty());
    core::spatialOrder(state);
    EXPECT_TRUE(state.pairStart.empty() && state.pairJ.empty() && state.pairShear.empty());
    EXPECT_TRUE(state.wallStart.empty() && state.mirrorI.empty());
    EXPECT_FALSE(state.prepared);
}
