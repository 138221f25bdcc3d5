// The spectral critical step (Simulation::spectralTimeStep): exact for one contact, and on a dense bonded
// bed, with and without a clump resting on it, the step at which a run really goes unstable (found by
// bisection) lies within 10 % of it; at half of it an undamped bed runs long with its ledger closed.
#include "SceneHelpers.h"

#include "bdem/base/Error.h"

#include <gtest/gtest.h>

#include <cstring>

#include <cmath>
#include <cstdio>

using namespace bdem;
using namespace bdem::test;

namespace {
constexpr double r = 0.005, k = 1e7;

double sphereMass(double radius, double density = 2600.0) { return density * 4.0 / 3.0 * M_PI * radius * radius * radius; }

/// A bonded 5 x 5 x 4 lattice of equal spheres on a floor (every face neighbour bonded), settled under
/// gravity with damping; with `clump`, a heavy 2 x 2 plate clump rests on its top. Returned undamped.
core::State settledBed(bool clump, int settleSteps = 30000) {
    core::Simulation sim;
    sim.setSettings(settings(Vec3(0, 0, -9.81), 0.6));
    const int m = sim.addMaterial(material(k, 0.7 * k, 0.5));
    const int heavy = sim.addMaterial(material(k, 0.7 * k, 0.5, 7800.0));
    sim.addPlane("floor", Vec3(0, 0, -r), Vec3::UnitZ(), wallMaterial(k, 0.7 * k, 0.5));
    constexpr int nx = 5, ny = 5, nz = 4;
    auto id = [&](int i, int j, int l) { return (l * ny + j) * nx + i; };
    for (int l = 0; l < nz; ++l)
        for (int j = 0; j < ny; ++j)
            for (int i = 0; i < nx; ++i) sim.addSphere(Vec3(2 * r * i, 2 * r * j, 2 * r * l), r, m, Vec3::Zero(), 0);
    const core::BondStrength strong{1e6, 1e6};
    for (int l = 0; l < nz; ++l)
        for (int j = 0; j < ny; ++j)
            for (int i = 0; i < nx; ++i) {
                if (i + 1 < nx) sim.addBond(id(i, j, l), id(i + 1, j, l), strong);
                if (j + 1 < ny) sim.addBond(id(i, j, l), id(i, j + 1, l), strong);
                if (l + 1 < nz) sim.addBond(id(i, j, l), id(i, j, l + 1), strong);
            }
    if (clump) {
        const double z = 2 * r * nz + 0.0002;
        sim.addClump({Vec3(0.01, 0.01, z), Vec3(0.02, 0.01, z), Vec3(0.01, 0.02, z), Vec3(0.02, 0.02, z)},
                     {r, r, r, r}, heavy);
    }
    sim.setAutomaticTimeStep(0.3);
    sim.step(settleSteps);
    core::Settings undamped = sim.settings();
    undamped.localDamping = 0.0;
    sim.setSettings(undamped);
    return sim.saveState();
}

/// Whether `steps` steps at dt from the state stay bounded: no guard stops them and the kinetic energy
/// does not grow a thousandfold (an unstable mode grows by a factor per step).
bool staysStable(const core::State& state, double dt, int steps = 4000) {
    core::Simulation sim;
    sim.loadState(state);
    sim.setTimeStep(dt, true);
    const double before = sim.energy().kinetic;
    try {
        sim.step(steps);
    } catch (const NumericalError&) {
        return false;
    }
    return sim.energy().kinetic < 1e3 * before + 1e-12;
}

/// The step where the run goes unstable, by bisection between a stable and an unstable step.
double instabilityStep(const core::State& state, double guess) {
    double stable = 0.5 * guess, unstable = 2.0 * guess;
    EXPECT_TRUE(staysStable(state, stable)) << "half the estimate already goes unstable";
    EXPECT_FALSE(staysStable(state, unstable)) << "twice the estimate still runs stably";
    for (int it = 0; it < 9; ++it) {
        const double mid = std::sqrt(stable * unstable);
        (staysStable(state, mid) ? stable : unstable) = mid;
    }
    return std::sqrt(stable * unstable);
}
} // namespace

TEST(SpectralStep, OneContactGivesItsAnalyticFrequency) {
    core::Simulation sim;
    sim.setSettings(settings());
    const int m = sim.addMaterial(material(k, 0.7 * k, 0.5));
    const double r2 = 0.008, overlap = 1e-5;
    sim.addSphere(Vec3::Zero(), r, m);
    sim.addSphere(Vec3(r + r2 - overlap, 0, 0), r2, m);
    const core::SpectralStep estimate = sim.spectralTimeStep(200, 1e-12);
    const double m1 = sphereMass(r), m2 = sphereMass(r2);
    const double a1 = r - 0.5 * overlap, a2 = r2 - 0.5 * overlap;
    const double normal = k * (1 / m1 + 1 / m2);
    const double shear = 0.7 * k * (1 / m1 + a1 * a1 / (0.4 * m1 * r * r) + 1 / m2 + a2 * a2 / (0.4 * m2 * r2 * r2));
    EXPECT_NEAR(estimate.largestEigenvalue / std::max(normal, shear), 1.0, 1e-6);
    EXPECT_EQ(estimate.contacts, 1u);

    // a sphere pressed on a wall: the wall is infinitely heavy
    core::Simulation onWall;
    onWall.setSettings(settings());
    const int w = onWall.addMaterial(material(k, 0.7 * k, 0.5));
    onWall.addPlane("floor", Vec3::Zero(), Vec3::UnitZ(), wallMaterial(k, 0.7 * k, 0.5));
    onWall.addSphere(Vec3(0, 0, r - overlap), r, w);
    const core::SpectralStep single = onWall.spectralTimeStep(200, 1e-12);
    const double a = r - overlap;
    const double expected = std::max(k / m1, 0.7 * k * (1 / m1 + a * a / (0.4 * m1 * r * r)));
    EXPECT_NEAR(single.largestEigenvalue / expected, 1.0, 1e-6);
    // the bound of criticalTimeStep is exact for one contact, up to its arm (the radius, not the centre's
    // distance to the wall): 0.14 % below
    EXPECT_GE(single.criticalStep, onWall.criticalTimeStep());
    EXPECT_NEAR(single.criticalStep / onWall.criticalTimeStep(), 1.0, 0.01);
}

TEST(SpectralStep, AWarmStartAgreesWithAColdOneInFewerIterations) {
    // a bed and clump barely settled (cheap enough for the sanitizer pass, which skips the long runs)
    const core::State bed = settledBed(true, 300);
    core::Simulation sim;
    sim.loadState(bed);
    const core::SpectralStep cold = sim.spectralTimeStep();
    sim.step(50);
    const core::State saved = sim.saveState();
    const core::SpectralStep warm = sim.spectralTimeStep();
    // the saved state holds the warm start: its next estimate is the running one's, bit for bit
    core::Simulation continued;
    continued.loadState(saved);
    const core::SpectralStep resumed = continued.spectralTimeStep();
    EXPECT_EQ(resumed.criticalStep, warm.criticalStep);
    EXPECT_EQ(resumed.iterations, warm.iterations);
    // without it the estimate starts cold
    core::State withoutWarmStart = saved;
    for (auto* mode : {&withoutWarmStart.stepModeTranslation, &withoutWarmStart.stepModeRotation,
                       &withoutWarmStart.clumpStepModeTranslation, &withoutWarmStart.clumpStepModeRotation}) {
        EXPECT_FALSE(mode->empty());
        mode->clear();
    }
    core::Simulation fresh;
    fresh.loadState(withoutWarmStart);
    const core::SpectralStep again = fresh.spectralTimeStep();
    EXPECT_NEAR(warm.criticalStep / again.criticalStep, 1.0, 2e-3);
    EXPECT_LT(warm.iterations, again.iterations);
    EXPECT_GT(cold.contacts, 200u);
    EXPECT_GE(cold.criticalStep, sim.criticalTimeStep());
}

TEST(SpectralStep, ARunContinuedFromASavedStateTakesTheSameSteps) {
    // The automatic step under the spectral limit, re-estimated at every rebuild from the last estimate's
    // vector; a state without that vector took other steps after the next rebuild (a packed bed's run
    // differed 458 steps after a reload).
    core::State bed = settledBed(true, 300);
    bed.settings.stepLimit = core::StepLimit::Spectral;
    // a skin so thin that the clump's landing rebuilds the lists, so estimates the step, again and again
    bed.settings.neighbourSkin = bed.skin = 1e-4 * r;
    core::Simulation straight, first;
    for (core::Simulation* sim : {&straight, &first}) {
        sim->loadState(bed);
        sim->setAutomaticTimeStep(0.5);
    }
    straight.step(4000);
    first.step(2000);
    const core::State saved = first.saveState();
    ASSERT_EQ(saved.stepModeTranslation.size(), saved.radius.size());
    core::Simulation resumed;
    resumed.loadState(saved);
    resumed.step(2000);
    ASSERT_GT(straight.neighbourBuilds(), first.neighbourBuilds()) << "no estimate after the reload";
    EXPECT_EQ(straight.timeStep(), resumed.timeStep());
    EXPECT_EQ(straight.time(), resumed.time());
    EXPECT_EQ(std::memcmp(straight.positions().data(), resumed.positions().data(), straight.positions().size() * sizeof(Vec3)), 0);
}

TEST(SpectralStep, ABondedBedGoesUnstableWithinTenPercentOfIt) {
    for (const bool clump : {false, true}) {
        const core::State bed = settledBed(clump);
        core::Simulation sim;
        sim.loadState(bed);
        const core::SpectralStep estimate = sim.spectralTimeStep();
        const double bound = sim.criticalTimeStep();
        const double measured = instabilityStep(bed, estimate.criticalStep);
        std::printf("[ measured ] bonded bed%s: unstable at %.4e s; spectral estimate %.4e s (%d iterations, %zu springs), "
                    "the bound %.4e s; unstable / estimate %.3f, estimate / bound %.2f\n",
                    clump ? " with a clump" : "", measured, estimate.criticalStep, estimate.iterations, estimate.contacts,
                    bound, measured / estimate.criticalStep, estimate.criticalStep / bound);
        EXPECT_NEAR(measured / estimate.criticalStep, 1.0, 0.10);
        // the Rayleigh quotient rises to the largest eigenvalue from below, so the estimate lies above the
        // real limit (the safety factor covers that), never below it by more than the bisection's
        // resolution (a factor 4^(1/512))
        EXPECT_LE(measured / estimate.criticalStep, 1.003);
        EXPECT_GE(estimate.criticalStep, bound);
    }
}

TEST(SpectralStep, TheAutomaticStepAtHalfOfItRunsLongWithTheLedgerClosed) {
    // the bonded bed with its clump, and a frictional packing that collapses under gravity (contacts open
    // and close all the time, so the margin for candidates that close matters)
    const core::State bed = settledBed(true);
    for (const auto& [packing, safety] : {std::pair{false, 0.5}, {true, 0.5}, {true, 0.35}}) {
        core::Simulation sim;
        if (packing) {
            sim.setSettings(settings(Vec3(0, 0, -9.81)));
            const int m = sim.addMaterial(material(1e6, 1e6, 0.5));
            addBox(sim, Vec3(-0.012, -0.012, -0.012), Vec3(0.092, 0.092, 0.3), wallMaterial(1e6, 1e6, 0.5));
            addLattice(sim, m, 5, 5, 5, Vec3::Zero(), 0.02, 0.0097, 0.01, 0.0001, 0.05, 11);
        } else {
            sim.loadState(bed);
        }
        const double boundStep = 0.5 * sim.criticalTimeStep();
        core::Settings spectral = sim.settings();
        spectral.stepLimit = core::StepLimit::Spectral;
        sim.setSettings(spectral);
        sim.setAutomaticTimeStep(safety);
        const double firstStep = sim.timeStep() * 0.5 / safety;
        const core::EnergyLedger start = sim.energy();
        const double scale = packing ? start.kinetic + 125 * sim.sphereMass(0) * 9.81 * 0.02
                                     : std::abs(start.gravityPotential) * 1e-3 + start.kinetic + start.bondStrain + start.contactStrain;
        double worst = 0;
        for (int block = 0; block < 20; ++block) {
            sim.step(2500);
            worst = std::max(worst, std::abs(sim.energy().residual()) / scale);
        }
        const double lastStep = sim.timeStep() * 0.5 / safety, lastBound = 0.5 * sim.criticalTimeStep();
        std::printf("[ measured ] %s, 50000 steps at %.2f of the spectral limit: its limit %.3e s at the start (%.2f "
                    "times the bound), %.3e s at the end (%.2f times), worst residual %.2e of the scale, %lld rebuilds\n",
                    packing ? "collapsing frictional packing" : "bonded bed with a clump", safety, 2 * firstStep, firstStep / boundStep,
                    2 * lastStep, lastStep / lastBound, worst, static_cast<long long>(sim.neighbourBuilds()));
        // never below the bound's step; longer once the contacts are dense
        EXPECT_GE(firstStep, boundStep);
        EXPECT_GT(lastStep, 1.1 * lastBound);
        // the frictional packing's first-order shear error (doc/engine.md) grows with the step: at 0.5 of
        // the spectral limit it is 4 times that at 0.5 of the bound (9e-3), at 0.35 about twice
        EXPECT_LT(worst, !packing ? 1e-3 : safety > 0.4 ? 6e-2 : 3e-2);
    }
}
