// Time-dependent loads on a clump (the fastener loads of runCyclic): at rest the floor carries weight plus
// load, an off-centre load tilts the body the way its torque says, the load's work closes the energy
// balance, and a run interrupted by save and load continues bit for bit.
#include "SceneHelpers.h"
#include "bdem/base/Error.h"
#include "bdem/core/State.h"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

using namespace bdem;
using namespace bdem::test;

namespace {

struct Slab {
    core::Simulation sim;
    int clump = -1, floor = -1;
};

/// A slab of 2 x 1 spheres of 10 mm lying on a floor plane, its members along x.
void buildSlab(Slab& s, double alpha) {
    s.sim.setSettings(settings(Vec3(0, 0, -9.81), alpha));
    const double k = 1e6, r = 0.01;
    const int m = s.sim.addMaterial(material(k, k, 0.5));
    s.floor = s.sim.addPlane("floor", Vec3::Zero(), Vec3::UnitZ(), wallMaterial(k, k, 0.5));
    s.clump = s.sim.addClump({Vec3(-r, 0, r), Vec3(r, 0, r)}, {r, r}, m);
}

/// Downward point force `magnitude(t)` at body point `offset` from the centroid (body frame).
core::Simulation::ClumpLoad pointLoad(std::function<double(double)> magnitude, Vec3 offset) {
    return [magnitude, offset](double t, const Vec3&, const core::Quat& q, Vec3& force, Vec3& torque) {
        force = Vec3(0, 0, -magnitude(t));
        torque = (q * offset).cross(force);
    };
}

} // namespace

TEST(ClumpLoad, FloorCarriesWeightPlusLoadAtRest) {
    Slab s;
    buildSlab(s, 0.7);
    const double load = 0.5; // [N], a few times the weight
    s.sim.setClumpLoad(s.clump, pointLoad([load](double t) { return load * std::min(1.0, t / 0.05); }, Vec3::Zero()));
    s.sim.setAutomaticTimeStep(0.5);
    while (s.sim.time() < 0.3) s.sim.step(1000);
    const double weight = s.sim.clumpMass(s.clump) * 9.81;
    EXPECT_NEAR(s.sim.walls()[s.floor].force.z() / (weight + load), 1.0, 1e-6);
}

TEST(ClumpLoad, OffCentreLoadTiltsTowardsItsPoint) {
    Slab s;
    buildSlab(s, 0.7);
    s.sim.setClumpLoad(s.clump, pointLoad([](double) { return 0.5; }, Vec3(0.01, 0, 0)));
    s.sim.setAutomaticTimeStep(0.5);
    while (s.sim.time() < 0.2) s.sim.step(1000);
    // the loaded (+x) sphere presses deeper into the floor than the other one
    const double deepLoaded = 0.01 - s.sim.positions()[1].z(), deepOther = 0.01 - s.sim.positions()[0].z();
    EXPECT_GT(deepLoaded, 2 * deepOther);
    // moment balance about the unloaded member's contact: the loaded sphere's floor force takes the
    // load and half the weight
    const double weight = s.sim.clumpMass(s.clump) * 9.81;
    EXPECT_NEAR(deepLoaded * 1e6 / (0.5 + 0.5 * weight), 1.0, 1e-5);
}

TEST(ClumpLoad, WorkOfAnOscillatingLoadClosesTheEnergyBalance) {
    Slab s;
    buildSlab(s, 0.0);
    const double f = 20.0;
    s.sim.setClumpLoad(s.clump, pointLoad([f](double t) { return 0.3 * (1 - std::cos(2 * std::numbers::pi * f * t)); },
                                          Vec3(0.004, 0, 0)));
    s.sim.setAutomaticTimeStep(0.3);
    double peakWork = 0, worst = 0;
    while (s.sim.time() < 0.2) {
        s.sim.step(500);
        const core::EnergyLedger e = s.sim.energy();
        peakWork = std::max(peakWork, std::abs(e.boundaryWork));
        worst = std::max(worst, std::abs(e.residual()));
    }
    ASSERT_GT(peakWork, 0.0);
    EXPECT_LT(worst / peakWork, 1e-4);
}

TEST(ClumpLoad, SaveAndLoadContinueBitForBit) {
    const auto magnitude = [](double t) { return 0.4 * (1 - std::sin(2 * std::numbers::pi * 20 * t - std::numbers::pi / 2)); };
    Slab straight, split;
    buildSlab(straight, 0.157);
    buildSlab(split, 0.157);
    for (Slab* s : {&straight, &split}) {
        s->sim.setClumpLoad(s->clump, pointLoad(magnitude, Vec3(0.006, 0, 0)));
        s->sim.setAutomaticTimeStep(0.5);
    }
    straight.sim.step(20000);
    split.sim.step(7000);
    const core::State saved = split.sim.saveState();
    core::Simulation resumed;
    resumed.loadState(saved);
    resumed.setClumpLoad(split.clump, pointLoad(magnitude, Vec3(0.006, 0, 0)));
    resumed.step(13000);
    ASSERT_EQ(resumed.stepCount(), straight.sim.stepCount());
    for (std::size_t i = 0; i < straight.sim.sphereCount(); ++i) {
        EXPECT_EQ(resumed.positions()[i], straight.sim.positions()[i]);
        EXPECT_EQ(resumed.velocities()[i], straight.sim.velocities()[i]);
    }
    EXPECT_EQ(resumed.walls()[0].force, straight.sim.walls()[0].force);
}

namespace {

/// An asymmetric body (three unequal spheres off a line) in free space: its inertia couples the axes, so
/// a torque about one world axis turns a free body about others too.
int addAsymmetricBody(core::Simulation& sim) {
    core::Settings s = settings();
    s.trackEnergy = true;
    sim.setSettings(s);
    const int m = sim.addMaterial(material(1e7, 1e7, 0.5));
    return sim.addClump({Vec3(0, 0, 0), Vec3(0.03, 0.005, 0), Vec3(0.01, 0.025, 0.012)}, {0.02, 0.012, 0.009}, m);
}

} // namespace

// The rails' hold on a sleeper: rotation about two world axes held, free about the third. The body must
// turn about that axis alone at tau_a / I_aa (I_aa constant while it does), whatever the torque about the
// held axes, and the energy balance must close with the held axes' reaction doing no work.
TEST(ClumpLoad, TwoHeldRotationAxesLeaveAPlanarRotationAboutTheThird) {
    const Vec3 torque(0.3e-4, 1.0e-4, -0.2e-4);
    const double dt = 1e-5;
    const int n = 20000;
    core::Simulation held, free;
    const int c = addAsymmetricBody(held);
    addAsymmetricBody(free);
    // it spins about every axis when the hold begins: the held components go, the free one stays
    held.setClumpVelocity(c, Vec3::Zero(), Vec3(3.0, 0.5, -2.0));
    held.setClumpDofs(c, core::HoldRotationX | core::HoldRotationZ);
    EXPECT_EQ(held.clumpAngularVelocity(c), Vec3(0, 0.5, 0));
    for (core::Simulation* sim : {&held, &free}) {
        sim->setClumpExternalLoad(c, Vec3::Zero(), torque);
        sim->setTimeStep(dt);
    }
    const core::Quat start = held.clumpOrientation(c);
    const core::Mat3 rotation = start.toRotationMatrix();
    const double inertiaYY = (rotation * held.clumpPrincipalInertia(c).asDiagonal() * rotation.transpose())(1, 1);
    held.step(n);
    free.step(n);
    const Eigen::AngleAxisd turn(held.clumpOrientation(c) * start.conjugate());
    EXPECT_LT(std::abs(std::abs(turn.axis().y()) - 1.0), 1e-12);
    // leapfrog under a constant angular acceleration a from w0: w after k steps w0 + k a dt, so the
    // angle is w0 n dt + a dt^2 n (n + 1) / 2
    const double a = torque.y() / inertiaYY;
    const double expected = 0.5 * n * dt + a * dt * dt * n * (n + 1) / 2.0;
    EXPECT_NEAR(turn.angle() * turn.axis().y() / expected, 1.0, 1e-9);
    EXPECT_NEAR(held.clumpAngularVelocity(c).y() / (0.5 + a * n * dt), 1.0, 1e-9);
    const core::EnergyLedger e = held.energy();
    // the ledger takes a clump's rotational energy at the half step, so its balance is open by about one
    // step's work; the reaction about the held axes, had it done work, would open it by far more
    const double stepWork = std::abs(torque.y() * held.clumpAngularVelocity(c).y()) * dt;
    ASSERT_GT(std::abs(e.boundaryWork), 1e4 * stepWork);
    EXPECT_LT(std::abs(e.residual()), 2 * stepWork);
    // without the hold the same torque turns the body about other axes too
    const Eigen::AngleAxisd freeTurn(free.clumpOrientation(c) * start.conjugate());
    EXPECT_LT(std::abs(freeTurn.axis().y()), 0.99);
}

TEST(ClumpLoad, ARotationHeldAboutOneAxisOnlyIsRefusedAndHoldsAreSaved) {
    core::Simulation sim;
    const int c = addAsymmetricBody(sim);
    EXPECT_THROW(sim.setClumpDofs(c, core::HoldRotationY), InputError);
    sim.setClumpDofs(c, core::FixX | core::HoldRotationX | core::HoldRotationY);
    sim.setClumpExternalLoad(c, Vec3(1e-3, 1e-3, 0), Vec3(1e-4, 2e-4, 3e-4));
    sim.setTimeStep(1e-5);
    const double x0 = sim.clumpPosition(c).x();
    sim.step(500);
    core::Simulation resumed;
    resumed.loadState(sim.saveState());
    EXPECT_EQ(resumed.saveState().clumpDofs, sim.saveState().clumpDofs);
    sim.step(500);
    resumed.setClumpExternalLoad(c, Vec3(1e-3, 1e-3, 0), Vec3(1e-4, 2e-4, 3e-4));
    resumed.step(500);
    EXPECT_EQ(resumed.clumpOrientation(c).coeffs(), sim.clumpOrientation(c).coeffs());
    EXPECT_EQ(resumed.clumpPosition(c), sim.clumpPosition(c));
    EXPECT_EQ(sim.clumpPosition(c).x(), x0);
    EXPECT_GT(sim.clumpAngularVelocity(c).z(), 0.0);
    EXPECT_EQ(sim.clumpAngularVelocity(c).head<2>(), Eigen::Vector2d::Zero());
    // a saved state that holds one axis only is damaged
    core::State bad = sim.saveState();
    bad.clumpDofs[c] = core::HoldRotationZ;
    EXPECT_THROW(core::Simulation().loadState(bad), InputError);
}
