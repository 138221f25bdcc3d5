// A contact whose pair is carried through a rigid rotation keeps its shear force in the contact plane,
// with unchanged magnitude, turned with the pair.
#include "SceneHelpers.h"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <stdexcept>

using namespace bdem;
using namespace bdem::test;

#define ASSERT_TRUE_OR_THROW(cond) \
    if (!(cond)) throw std::runtime_error("condition failed: " #cond)

namespace {
/// Two kinematic spheres in contact along x with a shear force along y, then rotated rigidly by 90
/// degrees about `axis` through their midpoint. Returns the shear before and after and the normal after.
struct Result {
    Vec3 before, after, normalAfter;
    Eigen::Matrix3d rotation;
};

Result rotatePair(const Vec3& axis) {
    core::Simulation sim;
    sim.setSettings(settings());
    const double r = 0.01, k = 1e6, overlap = 1e-4;
    const int m = sim.addMaterial(material(k, k, 0.5));
    const int a = sim.addSphere(Vec3(0, 0, 0), r, m);
    const int b = sim.addSphere(Vec3(2 * r - overlap, 0, 0), r, m);
    sim.setSphereDofs(a, core::FixAll);
    sim.setSphereDofs(b, core::FixAll);
    const double dt = 1e-5;
    sim.setTimeStep(dt);
    // build a shear force: slide b along y by 2e-5 m (below the slip limit mu kn overlap / ks = 5e-5 m)
    sim.setSphereVelocity(b, Vec3(0, 2e-3, 0), Vec3::Zero());
    sim.step(1000);
    sim.setSphereVelocity(b, Vec3::Zero(), Vec3::Zero());
    sim.step(1);
    Result out;
    ASSERT_TRUE_OR_THROW(sim.pairShearForce(a, b, out.before));

    const Vec3 centre = 0.5 * (sim.positions()[a] + sim.positions()[b]);
    const Vec3 armA = sim.positions()[a] - centre, armB = sim.positions()[b] - centre;
    const int steps = 20000;
    const double omega = 0.5 * std::numbers::pi / (steps * dt);
    const Vec3 spin = omega * axis.normalized();
    for (int n = 0; n < steps; ++n) {
        // chord velocities land each sphere exactly on its circle; both spin with the pair
        const Eigen::AngleAxisd next(omega * dt * (n + 1), axis.normalized());
        const Eigen::AngleAxisd now(omega * dt * n, axis.normalized());
        const Vec3 va = (next * armA - now * armA) / dt, vb = (next * armB - now * armB) / dt;
        // Straight chords cannot follow a circle exactly, so the spins are those of the rigid motion
        // that carries the chords: the contact points then have no tangential relative velocity, and
        // what is tested is only how the stored shear turns with the pair.
        const Vec3 d = sim.positions()[b] - sim.positions()[a];
        const Vec3 chordSpin = d.cross(vb - va) / d.squaredNorm() + spin.dot(d.normalized()) * d.normalized();
        sim.setSphereVelocity(a, va, chordSpin);
        sim.setSphereVelocity(b, vb, chordSpin);
        sim.step(1);
    }
    // one step at rest, so the stored shear belongs to the final contact plane; with the spins free for
    // it, as a pair held in every degree of freedom at rest keeps its stored spring as it was
    // (tests/physics/HeldAtRestTest.cpp)
    sim.setSphereVelocity(a, Vec3::Zero(), Vec3::Zero());
    sim.setSphereVelocity(b, Vec3::Zero(), Vec3::Zero());
    sim.setSphereDofs(a, core::FixTranslation);
    sim.setSphereDofs(b, core::FixTranslation);
    sim.step(1);
    sim.pairShearForce(a, b, out.after);
    out.normalAfter = (sim.positions()[b] - sim.positions()[a]).normalized();
    out.rotation = Eigen::AngleAxisd(0.5 * std::numbers::pi, axis.normalized()).toRotationMatrix();
    return out;
}
} // namespace

TEST(ShearRotation, TumblingPairKeepsShearInPlaneAndMagnitude) {
    const Result res = rotatePair(Vec3::UnitZ()); // the normal turns from x to y
    ASSERT_GT(res.before.norm(), 1.0);
    EXPECT_NEAR(res.after.norm() / res.before.norm(), 1.0, 1e-9);
    EXPECT_LT(std::abs(res.after.dot(res.normalAfter)) / res.after.norm(), 1e-6);
    EXPECT_LT((res.after - res.rotation * res.before).norm() / res.before.norm(), 1e-3);
}

TEST(ShearRotation, SpinAboutTheNormalTurnsTheShear) {
    const Result res = rotatePair(Vec3::UnitX()); // about the normal itself
    EXPECT_NEAR(res.after.norm() / res.before.norm(), 1.0, 1e-9);
    EXPECT_LT((res.after - res.rotation * res.before).norm() / res.before.norm(), 1e-3);
}

TEST(ShearRotation, ObliqueAxis) {
    const Result res = rotatePair(Vec3(1, 2, 3));
    EXPECT_NEAR(res.after.norm() / res.before.norm(), 1.0, 1e-9);
    EXPECT_LT(std::abs(res.after.dot(res.normalAfter)) / res.after.norm(), 1e-6);
    EXPECT_LT((res.after - res.rotation * res.before).norm() / res.before.norm(), 1e-3);
}
