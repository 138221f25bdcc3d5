// A periodic axis (y): bodies that cross the boundary move on as their unwrapped twins do, pairs across it
// act through the nearest image exactly as explicit image copies would, bonds that straddle it break at
// the load of interior ones, a periodic bed carries its weight on the floor, the ledger closes across
// wraps, a run is bit-identical for any thread count and continues bit-identically from a saved state.
#include "SceneHelpers.h"

#include "bdem/base/Error.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <numbers>

using namespace bdem;
using namespace bdem::test;

namespace {
constexpr double r = 0.005, k = 1e6;
constexpr double period = 0.1;

core::Settings periodicSettings(Vec3 gravity, double alpha = 0.0, int threads = 1) {
    core::Settings s = settings(gravity, alpha, threads);
    s.periodicAxis = 1;
    s.periodicOrigin = 0.0;
    s.periodicLength = period;
    return s;
}

/// A bonded triangle of three spheres and a two-sphere clump sliding along +y on a frictional floor,
/// started just below y = period so that both cross it. `periodic` false gives the unwrapped twin.
void slidingBodies(core::Simulation& sim, bool periodic, int threads = 1) {
    const Vec3 g(0, 0, -9.81);
    sim.setSettings(periodic ? periodicSettings(g, 0.0, threads) : settings(g, 0.0, threads));
    const int m = sim.addMaterial(material(k, k, 0.4));
    sim.addPlane("floor", Vec3::Zero(), Vec3::UnitZ(), wallMaterial(k, k, 0.4));
    const double y0 = period - 0.012;
    const Vec3 v(0.02, 0.6, 0);
    const double yClump = period - 0.015;
    const int a = sim.addSphere(Vec3(0, y0, r), r, m, v, 1);
    const int b = sim.addSphere(Vec3(2 * r, y0, r), r, m, v, 1);
    const int c = sim.addSphere(Vec3(r, y0 + std::sqrt(3.0) * r, r), r, m, v, 1);
    for (auto [i, j] : {std::pair{a, b}, {a, c}, {b, c}}) sim.addBond(i, j, core::BondStrength{50.0, 50.0});
    const int clump = sim.addClump({Vec3(0.03, yClump, r), Vec3(0.03, yClump + 1.5 * r, r)}, {r, r}, m);
    sim.setClumpVelocity(clump, Vec3(0, 0.8, 0), Vec3(0, 0, 3.0));
    sim.setTimeStep(1e-5);
}

/// A dilute gas of spheres between walls in x and z, periodic in y over [0, period), with a few
/// bonded pairs. `images` > 0 builds the non-periodic twin with that many copies on each side.
void gas(core::Simulation& sim, bool periodic, int images, double mu, double alpha = 0.0, int threads = 1,
         double dt = 1e-5) {
    const Vec3 g(0, 0, -9.81);
    sim.setSettings(periodic ? periodicSettings(g, alpha, threads) : settings(g, alpha, threads));
    const int m = sim.addMaterial(material(k, k, mu));
    const core::WallMaterial wall = wallMaterial(k, k, mu);
    sim.addPlane("floor", Vec3(0, 0, -0.006), Vec3::UnitZ(), wall);
    sim.addPlane("roof", Vec3(0, 0, 0.06), -Vec3::UnitZ(), wall);
    sim.addPlane("left", Vec3(-0.006, 0, 0), Vec3::UnitX(), wall);
    sim.addPlane("right", Vec3(0.046, 0, 0), -Vec3::UnitX(), wall);
    std::mt19937_64 rng(5);
    std::vector<std::pair<Vec3, Vec3>> bodies;
    for (int i = 0; i < 4; ++i)
        for (int j = 0; j < 8; ++j)
            for (int l = 0; l < 4; ++l) {
                const Vec3 site(0.0125 * i, 0.0125 * j + 0.002, 0.0125 * l);
                const Vec3 v(uniform(rng, -0.4, 0.4), uniform(rng, -0.4, 0.4) + 0.5, uniform(rng, -0.4, 0.4));
                bodies.emplace_back(site, v);
            }
    for (int copy = -images; copy <= images; ++copy) {
        const Vec3 shift(0, copy * period, 0);
        for (const auto& [x, v] : bodies) sim.addSphere(x + shift, r, m, v);
    }
    sim.setTimeStep(dt);
}

double maxDifference(const std::vector<Vec3>& a, const std::vector<Vec3>& b, std::size_t offset = 0) {
    double worst = 0;
    for (std::size_t s = 0; s < a.size(); ++s) worst = std::max(worst, (a[s] - b[s + offset]).norm());
    return worst;
}
} // namespace

TEST(Periodic, BodiesCrossingTheBoundaryMatchTheirUnwrappedTwinBitForBit) {
    core::Simulation periodic, twin;
    slidingBodies(periodic, true);
    slidingBodies(twin, false);
    for (int block = 0; block < 10; ++block) {
        periodic.step(500);
        twin.step(500);
        ASSERT_EQ(periodic.positions(), twin.positions()) << "after " << periodic.stepCount() << " steps";
        ASSERT_EQ(periodic.velocities(), twin.velocities());
        ASSERT_EQ(periodic.angularVelocities(), twin.angularVelocities());
        ASSERT_EQ(periodic.clumpOrientation(0).coeffs(), twin.clumpOrientation(0).coeffs());
    }
    // both crossed: their image is 1 and the wrapped view lies in the base period
    for (std::size_t s = 0; s < periodic.sphereCount(); ++s) {
        EXPECT_EQ(periodic.periodicImage(periodic.positions()[s]), 1) << "sphere " << s;
        const Vec3 w = periodic.wrappedPosition(periodic.positions()[s]);
        EXPECT_GE(w.y(), 0.0);
        EXPECT_LT(w.y(), period);
        EXPECT_NEAR(w.y() + period, periodic.positions()[s].y(), 1e-15);
    }
    EXPECT_EQ(periodic.brokenInTension() + periodic.brokenInShear(), 0u);
    EXPECT_GT(periodic.neighbourBuilds(), 2);
}

TEST(Periodic, PairsAcrossTheBoundaryActAsExplicitImagesDo) {
    // The twin holds five copies of the period side by side; its middle copy sees the same neighbours
    // as the periodic scene until a disturbance from the twin's open ends has crossed two periods,
    // which a dilute gas does not do in this time.
    constexpr int images = 2;
    core::Simulation periodic, twin;
    gas(periodic, true, 0, 0.3);
    gas(twin, false, images, 0.3);
    const std::size_t n = periodic.sphereCount();
    int acrossTheBoundary = 0;
    for (int block = 0; block < 20; ++block) {
        periodic.step(100);
        twin.step(100);
        for (auto [i, j] : periodic.candidatePairs())
            if (std::abs(periodic.positions()[j].y() - periodic.positions()[i].y()) > 0.5 * period) ++acrossTheBoundary;
    }
    ASSERT_GT(acrossTheBoundary, 0) << "no pair met across the boundary: the test proves nothing";
    // the twin's spheres of the middle copy (copy 0) follow the periodic ones, unwrapped, to round-off
    const std::size_t middle = images * n;
    const double position = maxDifference(periodic.positions(), twin.positions(), middle);
    const double velocity = maxDifference(periodic.velocities(), twin.velocities(), middle);
    std::printf("[ measured ] periodic against explicit images, 2000 steps: |dx| %.2e m, |dv| %.2e m/s, %d pair "
                "visits across the boundary\n", position, velocity, acrossTheBoundary);
    // round-off grows through the collisions; a pair missed or counted twice would differ by the overlap
    // of a contact (1e-5 m here) at once
    EXPECT_LT(position, 1e-9);
    EXPECT_LT(velocity, 1e-6);
}

TEST(Periodic, ABondStraddlingTheBoundaryBreaksAtTheLoadOfAnInteriorOne) {
    struct Outcome {
        std::int64_t step;
        double normalForce;
    };
    auto pull = [](double yA) {
        core::Simulation sim;
        sim.setSettings(periodicSettings(Vec3::Zero()));
        const int m = sim.addMaterial(material(1e8, 1e8, 0.5));
        // b sits 2r further along y; its position is given wrapped when that crosses the boundary
        double yB = yA + 2 * r;
        if (yB >= period) yB -= period;
        const int a = sim.addSphere(Vec3(0, yA, 0), r, m);
        const int b = sim.addSphere(Vec3(0, yB, 0), r, m);
        sim.setSphereDofs(a, core::FixAll);
        sim.setSphereDofs(b, core::FixAll);
        sim.addBond(a, b, core::BondStrength{3000.0, 3000.0});
        sim.setTimeStep(1e-6);
        // 1.3 N more per step: the strength is crossed inside a step, not on one
        sim.setSphereVelocity(b, Vec3(0, 1.3e-2, 0), Vec3::Zero());
        while (sim.bondBreaks().empty() && sim.stepCount() < 100000) sim.step(1);
        EXPECT_EQ(sim.brokenInTension(), 1u);
        return sim.bondBreaks().empty() ? Outcome{-1, 0.0} : Outcome{sim.bondBreaks()[0].step, sim.bondBreaks()[0].normalForce};
    };
    const Outcome interior = pull(0.5 * period - r);
    const Outcome straddling = pull(period - r); // the contact point lies on the boundary
    const Outcome wrapped = pull(period - 0.3 * r);
    ASSERT_GT(interior.step, 0);
    EXPECT_EQ(straddling.step, interior.step);
    EXPECT_EQ(wrapped.step, interior.step);
    EXPECT_NEAR(straddling.normalForce, interior.normalForce, 1e-6 * std::abs(interior.normalForce));
    EXPECT_NEAR(wrapped.normalForce, interior.normalForce, 1e-6 * std::abs(interior.normalForce));
}

TEST(Periodic, AColumnThroughTheBoundaryPutsItsWholeWeightOnTheFloor) {
    // A column of frictionless spheres that zigzags through the boundary (alternately just below y = L and
    // just above y = 0), held in y and in rotation, damped to rest on the floor: every contact of it acts
    // through the boundary. Its whole weight is on the floor, and it stands at its analytic height.
    constexpr int count = 10;
    constexpr double offset = 0.3 * r; // each sphere's distance from the boundary
    core::Simulation sim;
    core::Settings s = periodicSettings(Vec3(0, 0, -9.81), 0.7);
    sim.setSettings(s);
    const int m = sim.addMaterial(material(k, k, 0.0));
    const int floorWall = sim.addPlane("floor", Vec3::Zero(), Vec3::UnitZ(), wallMaterial(k, k, 0.0));
    const double cosine = std::sqrt(1.0 - offset * offset / (r * r)); // slant of a contact from vertical
    const double rise = 2 * r * cosine;
    for (int i = 0; i < count; ++i) {
        const int sphere = sim.addSphere(Vec3(0, i % 2 ? offset : period - offset, r + i * rise), r, m);
        sim.setSphereDofs(sphere, core::FixY | core::FixRotation);
    }
    sim.setAutomaticTimeStep(0.4);
    const double weight = count * sim.sphereMass(0) * 9.81;
    while (sim.stepCount() < 400000) {
        sim.step(2000);
        if (sim.unbalancedForceRatio() < 1e-11) break;
    }
    const double floorForce = sim.walls()[floorWall].force.z();
    // analytic: the floor overlap is the weight over k. Contact i (between spheres i and i + 1) carries the
    // weight above it, (count - 1 - i) m g, so its normal force is that over the cosine of its slant; its
    // overlap (force / k) shortens the rise sqrt((2r - overlap)^2 - (2 offset)^2) by overlap / cosine, to
    // first order (the second order is 1e-12 m here).
    const double mg = sim.sphereMass(0) * 9.81;
    double top = r - weight / k;
    for (int i = 0; i + 1 < count; ++i) top += rise - (count - 1 - i) * mg / (k * cosine * cosine);
    std::printf("[ measured ] zigzag column at rest after %lld steps: floor carries %.12f of the weight, top at "
                "%.9f m (analytic %.9f m)\n",
                static_cast<long long>(sim.stepCount()), floorForce / weight, sim.positions().back().z(), top);
    EXPECT_NEAR(floorForce / weight, 1.0, 1e-9);
    // the column shortens by 6e-7 m under its weight: 1e-9 m checks every contact's force to 0.2 %
    EXPECT_NEAR(sim.positions().back().z(), top, 1e-9);
}

TEST(Periodic, TheLedgerClosesAcrossWraps) {
    // frictionless, the balance closes to the scheme's O(dt^2) wobble; with friction the incremental shear
    // spring adds an error of first order in the step (doc/engine.md), so that run takes a shorter step
    for (const double mu : {0.0, 0.4}) {
        core::Simulation sim;
        const double dt = mu == 0.0 ? 1e-5 : 2.5e-6;
        gas(sim, true, 0, mu, 0.0, 1, dt);
        const core::EnergyLedger start = sim.energy();
        const double scale = start.kinetic + 128 * sim.sphereMass(0) * 9.81 * 0.05;
        double worst = 0;
        const int blocks = static_cast<int>(std::lround(0.2 / (1000 * dt)));
        for (int block = 0; block < blocks; ++block) {
            sim.step(1000);
            worst = std::max(worst, std::abs(sim.energy().residual()) / scale);
        }
        int wrapped = 0;
        for (const Vec3& x : sim.positions()) wrapped += sim.periodicImage(x) != 0;
        std::printf("[ measured ] periodic gas, friction %.1f, %lld steps of %.1e s: %d of 128 spheres outside the base "
                    "period, worst residual %.2e of the scale\n", mu, static_cast<long long>(sim.stepCount()), dt, wrapped, worst);
        EXPECT_GT(wrapped, 10);
        EXPECT_LT(worst, mu == 0.0 ? 1e-3 : 2e-2);
        if (mu > 0) {
            EXPECT_GT(sim.energy().frictionDissipated, 1e-3 * scale);
        }
    }
}

TEST(Periodic, BitIdenticalForOneTwoAndFourThreadsWithWrappingBodies) {
    std::vector<std::vector<Vec3>> results;
    for (const int threads : {1, 2, 4}) {
        core::Simulation sim;
        gas(sim, true, 0, 0.4, 0.1, threads);
        sim.step(8000);
        results.push_back(sim.positions());
        core::Simulation bodies;
        slidingBodies(bodies, true, threads);
        bodies.step(3000);
        results.back().insert(results.back().end(), bodies.positions().begin(), bodies.positions().end());
    }
    EXPECT_EQ(results[0], results[1]);
    EXPECT_EQ(results[0], results[2]);
}

TEST(Periodic, ContinuesBitIdenticallyFromASavedState) {
    core::Simulation whole, first;
    gas(whole, true, 0, 0.4);
    gas(first, true, 0, 0.4);
    whole.step(6000);
    first.step(3000);
    core::Simulation second;
    second.loadState(first.saveState());
    second.step(3000);
    EXPECT_EQ(whole.positions(), second.positions());
    EXPECT_EQ(whole.velocities(), second.velocities());
    EXPECT_EQ(second.settings().periodicAxis, 1);
}

TEST(Periodic, APeriodShorterThanTwoNeighbourReachesIsRefused) {
    core::Simulation sim;
    core::Settings s = periodicSettings(Vec3::Zero());
    s.periodicLength = 0.015; // below 2 (2 r + skin) = 0.0204 m
    sim.setSettings(s);
    const int m = sim.addMaterial(material(k, k, 0.5));
    sim.addSphere(Vec3(0, 0.005, 0), r, m);
    try {
        sim.setTimeStep(1e-6);
        FAIL() << "a period of 0.015 m for spheres of radius 0.005 m was accepted";
    } catch (const InputError& e) {
        EXPECT_NE(std::string(e.what()).find("periodicLength"), std::string::npos) << e.what();
    }
    core::Settings bad = periodicSettings(Vec3::Zero());
    bad.periodicLength = -1;
    EXPECT_THROW(core::Simulation().setSettings(bad), InputError);
    bad.periodicLength = period;
    bad.periodicAxis = 3;
    EXPECT_THROW(core::Simulation().setSettings(bad), InputError);
}

TEST(Periodic, APlaneAcrossThePeriodicAxisIsRefused) {
    core::Simulation sim;
    sim.setSettings(periodicSettings(Vec3::Zero()));
    const int m = sim.addMaterial(material(k, k, 0.5));
    sim.addSphere(Vec3(0, 0.05, 0), r, m);
    sim.addPlane("endWall", Vec3::Zero(), Vec3::UnitY(), wallMaterial(k, k, 0.5));
    try {
        sim.setTimeStep(1e-6);
        FAIL() << "an end wall across the periodic axis was accepted";
    } catch (const InputError& e) {
        EXPECT_NE(std::string(e.what()).find("endWall"), std::string::npos) << e.what();
    }
}

// The wrapped view that the tools use to judge where a particle is (Settings::wrapped, imageOf,
// nearestImage), at the boundary itself and just below it, from an origin that is not zero.
TEST(Periodic, TheWrappedViewPutsEveryPointInTheBasePeriod) {
    core::Settings s = periodicSettings(Vec3::Zero());
    s.periodicOrigin = -0.03;
    const double lo = s.periodicOrigin, hi = s.periodicOrigin + period;
    EXPECT_EQ(s.imageOf(Vec3(0, lo, 0)), 0);
    EXPECT_EQ(s.imageOf(Vec3(0, std::nextafter(lo, -1.0), 0)), -1);
    EXPECT_EQ(s.imageOf(Vec3(0, hi, 0)), 1);
    EXPECT_EQ(s.imageOf(Vec3(0, lo + 2.5 * period, 0)), 2);
    for (double y : {lo - 3.7 * period, std::nextafter(lo, -1.0), lo, 0.0, std::nextafter(hi, -1.0), hi, hi + 5.2 * period}) {
        const Vec3 w = s.wrapped(Vec3(0.4, y, -0.2));
        EXPECT_GE(w.y(), lo) << y;
        EXPECT_LE(w.y(), hi) << y; // a point a rounding below lo may land on hi itself
        EXPECT_EQ(w.x(), 0.4);
        EXPECT_EQ(w.z(), -0.2);
        EXPECT_NEAR(std::remainder(w.y() - y, period), 0.0, 1e-15) << y;
    }
    EXPECT_NEAR(s.nearestImage(Vec3(0, 0.6 * period, 0)).y(), -0.4 * period, 1e-16);
    EXPECT_NEAR(s.nearestImage(Vec3(0, -0.6 * period, 0)).y(), 0.4 * period, 1e-16);
    EXPECT_EQ(s.nearestImage(Vec3(0.3, 0.2 * period, 0.1)), Vec3(0.3, 0.2 * period, 0.1));
    const core::Settings none = settings(Vec3::Zero(), 0.0, 1);
    EXPECT_EQ(none.wrapped(Vec3(1, 7, 3)), Vec3(1, 7, 3));
    EXPECT_EQ(none.imageOf(Vec3(1, 7, 3)), 0);
}
