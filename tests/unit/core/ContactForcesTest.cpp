// Each part of the contact law against its analytic answer.
#include "bdem/core/ContactForces.h"
#include "bdem/core/Material.h"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

using namespace bdem::core;
using namespace bdem::core::contact;

TEST(ContactForces, NormalSpringIsStiffnessTimesOverlapAndPullsOnlyInTension) {
    EXPECT_DOUBLE_EQ(normalSpring(1e8, 2e-5), 2000.0);
    EXPECT_DOUBLE_EQ(normalSpring(1e8, -1e-5), -1000.0);
}

TEST(ContactForces, NormalSpringEnergyIsTheWorkOfClosingTheOverlap) {
    const double kn = 3e7, overlap = 4e-5;
    // the work integral of kn x dx from 0 to the overlap, by the midpoint rule (exact for a linear force)
    double work = 0;
    const int steps = 1000;
    for (int k = 0; k < steps; ++k) work += normalSpring(kn, (k + 0.5) * overlap / steps) * overlap / steps;
    EXPECT_NEAR(normalSpringEnergy(kn, overlap), work, 1e-12 * work);
    EXPECT_DOUBLE_EQ(shearSpringEnergy(Vec3(30, 40, 0), 1e6), 0.5 * 2500 / 1e6);
    EXPECT_EQ(shearSpringEnergy(Vec3(30, 40, 0), 0.0), 0.0);
}

TEST(ContactForces, ShearTurnsWithTheContactPlaneAndKeepsItsMagnitude) {
    Vec3 shear(3, 0, 0); // in the plane of normal z
    const double angle = 0.2;
    const Vec3 n(std::sin(angle), 0, std::cos(angle)); // the normal tilted about y
    rotateShearIntoPlane(shear, n, 0.0, 1e-6);
    EXPECT_NEAR(shear.dot(n), 0.0, 1e-14);
    EXPECT_NEAR(shear.norm(), 3.0, 1e-14);
    // a spin about the normal turns the shear by spin * dt about it
    Vec3 spun(2, 0, 0);
    const double spin = 0.01, dt = 1.0;
    rotateShearIntoPlane(spun, Vec3::UnitZ(), spin, dt);
    EXPECT_NEAR(std::atan2(spun.y(), spun.x()), spin * dt, 1e-6);
    EXPECT_NEAR(spun.norm(), 2.0, 1e-14);
    Vec3 zero = Vec3::Zero();
    rotateShearIntoPlane(zero, n, 1.0, 1.0);
    EXPECT_EQ(zero, Vec3::Zero());
}

TEST(ContactForces, ShearIncrementIsStiffnessTimesTangentialDisplacement) {
    Vec3 shear(1, 0, 0);
    addShearIncrement(shear, 2e6, 1e-6, Vec3(0.5, -0.25, 0));
    EXPECT_DOUBLE_EQ(shear.x(), 2.0);
    EXPECT_DOUBLE_EQ(shear.y(), -0.5);
}

TEST(ContactForces, CoulombCapHoldsBelowTheLimitAndSlidesBackOntoItAbove) {
    Vec3 below(3, 4, 0);
    EXPECT_LT(coulombCap(below, 5.5), 0.0);
    EXPECT_EQ(below, Vec3(3, 4, 0));
    Vec3 above(6, 8, 0);
    EXPECT_DOUBLE_EQ(coulombCap(above, 5.0), 10.0);
    EXPECT_NEAR(above.norm(), 5.0, 1e-14);
    EXPECT_NEAR(above.normalized().dot(Vec3(0.6, 0.8, 0)), 1.0, 1e-14);
    // the slip is (10 - 5) / ks long and the force along it is the limit
    const double ks = 1e5;
    EXPECT_DOUBLE_EQ(slipWork(10.0, 5.0, ks), 5.0 * (10.0 - 5.0) / ks);
}

TEST(ContactForces, DashpotsAreTwoZetaRootKmTimesVelocity) {
    Material a;
    a.normalStiffness = 2e6;
    a.shearStiffness = 1e6;
    a.normalRestitution = 0.5;
    a.shearRestitution = 0.5;
    const ContactLaw law = combine(a, a, StiffnessConvention::PerContact);
    const double mass = 0.03, root = std::sqrt(mass);
    const double zeta = -std::log(0.5) / std::sqrt(std::numbers::pi * std::numbers::pi + std::log(0.5) * std::log(0.5));
    const double cn = 2 * zeta * std::sqrt(2e6 * mass), cs = 2 * zeta * std::sqrt(1e6 * mass);
    const Viscous v = dashpots(law, root, 0.1, Vec3(0, 0.2, 0));
    EXPECT_NEAR(v.normal, cn * 0.1, 1e-12 * cn);
    EXPECT_NEAR(v.shear.y(), cs * 0.2, 1e-12 * cs);
    EXPECT_NEAR(v.power, cn * 0.01 + cs * 0.04, 1e-12 * cn);
}

TEST(ContactForces, ABondBreaksInTensionAtItsStrengthThenInShear) {
    const BondStrength strength{3000, 2000};
    EXPECT_EQ(bondFate(-2999.9, 0, strength), BondFate::Holds);
    EXPECT_EQ(bondFate(-3000, 0, strength), BondFate::BreaksInTension);
    EXPECT_EQ(bondFate(500, 1999.9, strength), BondFate::Holds);
    EXPECT_EQ(bondFate(500, 2000, strength), BondFate::BreaksInShear);
    EXPECT_EQ(bondFate(-3000, 2500, strength), BondFate::BreaksInTension) << "tension is tested first";
}

TEST(ContactForces, ACompressiveForcePushesBodyIAwayFromJ) {
    const Vec3 n = Vec3::UnitX(); // from i to j
    const Vec3 f = contactForce(100.0, Vec3(0, 7, 0), n);
    EXPECT_EQ(f, Vec3(-100, 7, 0));
}
