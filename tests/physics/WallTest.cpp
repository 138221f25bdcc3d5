// Walls: a triangle facet carries a resting sphere like a plane; a force-controlled (servo) plate
// converges to its target force; a moving wall does work that the ledger books; a mesh's facets that
// meet at an edge push a sphere there once, flat or at a ridge, and one crossing it moves as on a plane.
#include "SceneHelpers.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <utility>
#include <vector>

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

namespace {

// A flat square of two triangles whose shared diagonal runs along y = x.
std::vector<std::array<Vec3, 3>> flatQuad() {
    return {{Vec3(-1, -1, 0), Vec3(1, -1, 0), Vec3(1, 1, 0)}, {Vec3(-1, -1, 0), Vec3(1, 1, 0), Vec3(-1, 1, 0)}};
}

struct Slide {
    std::vector<Vec3> path;
    double residual = 0, scale = 0;
};

// A sphere sliding and rolling over a floor (the quad mesh, or the plane it lies in), crossing the diagonal.
Slide slideAcross(bool mesh, const Vec3& start, const Vec3& velocity) {
    core::Simulation sim;
    core::Settings s = settings(Vec3(0, 0, -9.81));
    s.trackEnergy = true;
    sim.setSettings(s);
    const double k = 1e6, r = 0.02;
    const int m = sim.addMaterial(material(k, k, 0.3));
    if (mesh) sim.addMesh("quad", flatQuad(), wallMaterial(k, k, 0.3));
    else sim.addPlane("floor", Vec3::Zero(), Vec3::UnitZ(), wallMaterial(k, k, 0.3));
    const int sphere = sim.addSphere(start, r, m, velocity);
    sim.setTimeStep(2e-6);
    Slide out;
    for (int n = 0; n < 80; ++n) {
        sim.step(250);
        out.path.push_back(sim.positions()[sphere]);
    }
    out.residual = sim.energy().residual();
    out.scale = 0.5 * sim.sphereMass(sphere) * velocity.squaredNorm();
    return out;
}

} // namespace

TEST(Wall, ASphereOverTheSharedEdgeOfTwoFlatFacetsIsPushedOnce) {
    // The sphere stands over triangle 1, 0.0014 m from the diagonal: triangle 2's closest point, on the
    // diagonal, is within its radius too, but it touches the flat floor at one point only.
    const double k = 1e6, r = 0.02, height = 0.0199;
    auto firstForce = [&](bool mesh) {
        core::Simulation sim;
        sim.setSettings(settings());
        const int m = sim.addMaterial(material(k, k, 0.0));
        if (mesh) sim.addMesh("quad", flatQuad(), wallMaterial(k, k, 0.0));
        else sim.addPlane("floor", Vec3::Zero(), Vec3::UnitZ(), wallMaterial(k, k, 0.0));
        const int s = sim.addSphere(Vec3(0.002, 0.0, height), r, m);
        sim.setTimeStep(1e-6);
        sim.step(1);
        return Vec3(sim.contactForces()[s]);
    };
    const Vec3 plane = firstForce(false), mesh = firstForce(true);
    EXPECT_NEAR(plane.z(), k * (r - height), 1e-9 * k * (r - height));
    EXPECT_NEAR((mesh - plane).norm(), 0.0, 1e-9 * plane.norm()) << "mesh " << mesh.transpose() << ", plane " << plane.transpose();
}

TEST(Wall, ASphereOnARidgeIsPushedOnceByTheTwoFacetsThatMeetThere) {
    // a roof whose two facets meet at a convex ridge along y; the sphere right above it touches the ridge
    const double k = 1e6, r = 0.02, height = 0.0199;
    core::Simulation sim;
    sim.setSettings(settings());
    const int m = sim.addMaterial(material(k, k, 0.0));
    sim.addMesh("roof", {{Vec3(0, -1, 0), Vec3(0, 1, 0), Vec3(-1, 0, -1)}, {Vec3(0, 1, 0), Vec3(0, -1, 0), Vec3(1, 0, -1)}},
                wallMaterial(k, k, 0.0));
    const int s = sim.addSphere(Vec3(0.0, 0.0, height), r, m);
    sim.setTimeStep(1e-6);
    sim.step(1);
    const Vec3 f = sim.contactForces()[s];
    EXPECT_NEAR(f.z(), k * (r - height), 1e-9 * k * (r - height));
    EXPECT_NEAR(f.x(), 0.0, 1e-12);
}

TEST(Wall, ASphereCrossingTheSharedEdgeOfTwoFlatFacetsMovesAsOnThePlane) {
    // with friction: the shear history passes to the next facet whichever way the sphere crosses
    const double r = 0.02, seat = r - 9.81 * 2600 * 4.0 / 3.0 * 3.14159265358979 * r * r * r / 1e6;
    for (const auto& [start, velocity] : {std::pair{Vec3(0.004, -0.004, seat), Vec3(-0.2, 0.1, 0.0)},
                                          std::pair{Vec3(-0.004, 0.004, seat), Vec3(0.2, -0.1, 0.0)}}) {
        const Slide plane = slideAcross(false, start, velocity), mesh = slideAcross(true, start, velocity);
        double worst = 0;
        for (std::size_t n = 0; n < plane.path.size(); ++n) worst = std::max(worst, (mesh.path[n] - plane.path[n]).norm());
        EXPECT_LT(worst, 1e-9) << "starting at " << start.transpose();
        const Vec3 end = mesh.path.back();
        EXPECT_LT((start.x() - start.y()) * (end.x() - end.y()), 0.0) << "the sphere did not get across";
        EXPECT_NEAR(mesh.residual, plane.residual, 1e-9 * plane.scale) << "the ledger books what the plane's does";
    }
}
