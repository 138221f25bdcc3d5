#include "bdem/core/MassProperties.h"

#include <gtest/gtest.h>

#include <numbers>

using namespace bdem::core;

namespace {
constexpr double pi = std::numbers::pi;
}

TEST(MassProperties, SingleSphereMatchesTheSolid) {
    const double r = 0.02, rho = 2600;
    const MassProperties voxel = sphereUnionMassProperties({Vec3(0.1, -0.2, 0.3)}, {r}, rho);
    const MassProperties exact = solidSphere(Vec3(0.1, -0.2, 0.3), r, rho);
    EXPECT_NEAR(voxel.mass / exact.mass, 1.0, 1e-3);
    EXPECT_NEAR((voxel.centroid - exact.centroid).norm(), 0.0, 1e-6 * r);
    for (int k = 0; k < 3; ++k) EXPECT_NEAR(voxel.inertia(k, k) / exact.inertia(k, k), 1.0, 2e-3);
    EXPECT_NEAR(voxel.inertia(0, 1), 0.0, 1e-6 * exact.inertia(0, 0));
}

TEST(MassProperties, OverlapIsCountedOnce) {
    // Two spheres of radius r with centres d = r apart: union = 2 V - lens, lens = pi (4r + d)(2r - d)^2 / 12.
    const double r = 0.01, d = 0.01;
    const MassProperties props = sphereUnionMassProperties({Vec3(0, 0, 0), Vec3(d, 0, 0)}, {r, r}, 1.0);
    const double sphere = 4.0 / 3.0 * pi * r * r * r;
    const double lens = pi * (4 * r + d) * (2 * r - d) * (2 * r - d) / 12.0;
    EXPECT_NEAR(props.volume / (2 * sphere - lens), 1.0, 1e-3);
    EXPECT_NEAR(props.centroid.x(), d / 2, 1e-6 * r);
}

TEST(MassProperties, TangentDumbbellInertia) {
    const double r = 0.01, rho = 1000;
    const MassProperties props =
        sphereUnionMassProperties({Vec3(-r, 0, 0), Vec3(r, 0, 0)}, {r, r}, rho);
    const double m = rho * 4.0 / 3.0 * pi * r * r * r;
    const PrincipalAxes axes = principalAxes(props.inertia);
    EXPECT_NEAR(axes.moments[0] / (2 * 0.4 * m * r * r), 1.0, 3e-3);              // about the long axis
    EXPECT_NEAR(axes.moments[2] / (2 * (0.4 * m * r * r + m * r * r)), 1.0, 3e-3); // perpendicular
    EXPECT_NEAR(std::abs(axes.axes.col(0).x()), 1.0, 1e-9);
    EXPECT_NEAR(axes.axes.determinant(), 1.0, 1e-12);
}

TEST(MassProperties, BoxFormula) {
    const MassProperties box = solidBox(Vec3::Zero(), Vec3(2.6, 0.3, 0.2), 2800);
    EXPECT_DOUBLE_EQ(box.mass, 2.6 * 0.3 * 0.2 * 2800);
    EXPECT_DOUBLE_EQ(box.inertia(0, 0), box.mass / 12 * (0.09 + 0.04));
}

TEST(MassProperties, PrincipalAxesOfARotatedTensor) {
    const Mat3 diagonal = Vec3(1.0, 2.0, 3.0).asDiagonal();
    const Mat3 rotation = Eigen::AngleAxisd(0.7, Vec3(1, 2, 3).normalized()).toRotationMatrix();
    const PrincipalAxes axes = principalAxes(rotation * diagonal * rotation.transpose());
    EXPECT_NEAR(axes.moments[0], 1.0, 1e-12);
    EXPECT_NEAR(axes.moments[2], 3.0, 1e-12);
    EXPECT_NEAR((axes.axes * Vec3(1.0, 2.0, 3.0).asDiagonal() * axes.axes.transpose() -
                 rotation * diagonal * rotation.transpose()).norm(), 0.0, 1e-12);
}
