// Walls: a triangle facet carries a resting sphere like a plane; a force-controlled (servo) plate
// converges to its target force; a moving wall does work that the ledger books.
#include "SceneHelpers.h"

#include <gtest/gtest.h>

#include <cmath>

using namespace bdem;
using namespace bdem::test;

TEST(Wall, SphereRestsOnATriangleFacetAsOnAPlane) {
    core::Simulation sim;
    sim.setSettings(settings(Vec3(0, 0, -9.81), 0.7));
    const double k = 1e6, r = 0.02;
    const int m = sim.addMaterial(material(k, k, 0.5));
    const int floor = sim.addMesh("facet", {{Vec3(-1, -1, 0), Vec3(1, -1, 0), Vec3(0, 1, 0)}}, wallMaterial(k, k, 0.5));
    const int s = sim.addSphere(Vec3(0.1, 0.05, r + 1e-4), r, m);
    sim.setAutomaticTimeStep(0.5);
    sim.step(30000);
    const double weight = sim.sphereMass(s) * 9.81;
    EXPECT_NEAR(sim.walls()[floor].force.z() / weight, 1.0, 1e-6);
    EXPECT_NEAR((r - sim.positions()[s].z()) / (weight / k), 1.0, 1e-6);
}

TEST(Wall, SphereOnAFacetEdgeIsPushedAlongTheEdgeNormal) {
    // centre beyond the facet's edge: the contact is with the edge, its normal through the closest point
    core::Simulation sim;
    sim.setSettings(settings());
    const double k = 1e6, r = 0.02;
    const int m = sim.addMaterial(material(k, k, 0.0));
    sim.addMesh("facet", {{Vec3(0, -1, 0), Vec3(0, 1, 0), Vec3(-1, 0, 0)}}, wallMaterial(k, k, 0.0));
    const int s = sim.addSphere(Vec3(0.01, 0, 0.01), r, m); // closest point (0, 0, 0) at distance sqrt(2) 0.01
    sim.setTimeStep(1e-6);
    sim.step(1);
    const Vec3 f = sim.contactForces()[s];
    const double overlap = r - std::sqrt(2.0) * 0.01;
    EXPECT_NEAR(f.norm(), k * overlap, 1e-9 * k * overlap);
    EXPECT_NEAR(f.normalized().dot(Vec3(1, 0, 1).normalized()), 1.0, 1e-12);
}

TEST(Wall, ServoPlateReachesItsTargetForce) {
    core::Simulation sim;
    sim.setSettings(settings(Vec3(0, 0, -9.81), 0.7));
    const double k = 1e6;
    const int m = sim.addMaterial(material(k, k, 0.5));
    // frictionless box walls, so the floor carries the whole vertical load (no silo effect)
    addBox(sim, Vec3(-0.011, -0.011, 0.0), Vec3(0.091, 0.091, 1.0), wallMaterial(k, k, 0.0));
    const int floor = 4; // addBox order: x low, x high, y low, y high, z low, z high
    const int plate = sim.addPlane("plate", Vec3(0, 0, 0.09), -Vec3::UnitZ(), wallMaterial(k, k, 0.5));
    addLattice(sim, m, 5, 5, 4, Vec3(0, 0, 0.011), 0.0205, 0.0095, 0.01, 0.0002, 0.0, 4);
    const double target = 200.0; // N pushed onto the spheres, along the plate's normal (-z)
    sim.setWallServo(plate, -Vec3::UnitZ(), target, 1e-3, 0.5);
    sim.setAutomaticTimeStep(0.5);
    sim.step(80000);
    EXPECT_NEAR(-sim.walls()[plate].force.z() / target, 1.0, 0.01);
    EXPECT_LT(std::abs(sim.walls()[plate].velocity.z()), 1e-3);
    // the floor carries the plate's push plus the spheres' weight
    double weight = 0;
    for (std::size_t s = 0; s < sim.sphereCount(); ++s) weight += sim.sphereMass(static_cast<int>(s)) * 9.81;
    EXPECT_NEAR(sim.walls()[floor].force.z() / (target + weight), 1.0, 0.02);
}

TEST(Wall, WorkOfAMovingWallIsBooked) {
    core::Simulation sim;
    sim.setSettings(settings());
    const double k = 1e6, r = 0.01;
    const int m = sim.addMaterial(material(k, k, 0.3));
    sim.addPlane("floor", Vec3::Zero(), Vec3::UnitZ(), wallMaterial(k, k, 0.3));
    const int piston = sim.addPlane("piston", Vec3(0, 0, 2 * r + 1e-3), -Vec3::UnitZ(), wallMaterial(k, k, 0.3));
    sim.addSphere(Vec3(0, 0, r), r, m);
    sim.setWallVelocity(piston, Vec3(0, 0, -0.01));
    sim.setAutomaticTimeStep(0.3);
    sim.step(20000);
    const core::EnergyLedger e = sim.energy();
    EXPECT_GT(e.boundaryWork, 1e-6); // the piston compressed the sphere
    EXPECT_LT(std::abs(e.residual()) / e.boundaryWork, 1e-2);
}

// The step bound of a contact with a mesh facet took the z axis as the contact normal; for a clump the
// arm to the contact point then points the wrong way. The same clump against a vertical plane and against
// a vertical facet in the same place must get the same critical step.
TEST(Wall, AMeshFacetBoundsTheStepLikeThePlaneItLiesIn) {
    const double k = 1e6;
    const auto criticalStep = [&](bool mesh) {
        core::Simulation sim;
        sim.setSettings(settings());
        const int m = sim.addMaterial(material(k, 0.4 * k, 0.5));
        if (mesh)
            sim.addMesh("side", {{Vec3(0, -1, -1), Vec3(0, 1, -1), Vec3(0, 0, 1)}}, wallMaterial(k, 0.4 * k, 0.5));
        else
            sim.addPlane("side", Vec3(0, 0, 0), Vec3(1, 0, 0), wallMaterial(k, 0.4 * k, 0.5));
        // an uneven dumbbell along z, both spheres touching the wall at x = 0
        sim.addClump({Vec3(0.0195, 0, 0), Vec3(0.0145, 0, 0.05)}, {0.02, 0.015}, m);
        sim.setAutomaticTimeStep(0.5);
        return sim.criticalTimeStep();
    };
    const double plane = criticalStep(false), facet = criticalStep(true);
    ASSERT_TRUE(std::isfinite(plane));
    EXPECT_NEAR(facet / plane, 1.0, 1e-12);
}
