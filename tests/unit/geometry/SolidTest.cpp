// Closed triangle meshes as solids: validity checks, inside tests, and mass properties against the
// closed-form values of a box and of a tapered prism.
#include "bdem/base/Error.h"
#include "bdem/geometry/Solid.h"

#include <Eigen/Geometry>
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <unistd.h>

using namespace bdem;
using namespace bdem::geometry;

TEST(Solid, BoxMassPropertiesAreTheClosedForm) {
    const Vec3 lo(-1.3, -0.16, 0.2), hi(1.3, 0.16, 0.43);
    const Solid box = boxSolid(lo, hi, "box");
    const Vec3 size = hi - lo;
    const double volume = size.prod();
    EXPECT_NEAR(box.moments().volume, volume, 1e-12 * volume);
    EXPECT_LT((box.moments().centroid - 0.5 * (lo + hi)).norm(), 1e-12);
    const Mat3& I = box.moments().inertia;
    EXPECT_NEAR(I(0, 0), volume / 12 * (size.y() * size.y() + size.z() * size.z()), 1e-10 * I(0, 0));
    EXPECT_NEAR(I(1, 1), volume / 12 * (size.x() * size.x() + size.z() * size.z()), 1e-10 * I(1, 1));
    EXPECT_NEAR(I(2, 2), volume / 12 * (size.x() * size.x() + size.y() * size.y()), 1e-10 * I(2, 2));
    EXPECT_NEAR(I(0, 1), 0.0, 1e-12);
    EXPECT_TRUE(box.contains(Vec3(0, 0, 0.3)));
    EXPECT_FALSE(box.contains(Vec3(0, 0, 0.44)));
    EXPECT_NEAR(box.distanceToSurface(Vec3(0, 0, 0.3)), 0.1, 1e-12);
    EXPECT_NEAR(box.nearestFacetNormal(Vec3(0.1, 0.0, 0.21)).z(), -1.0, 1e-12);
    EXPECT_NEAR(box.nearestFacetNormal(Vec3(1.29, 0.0, 0.3)).x(), 1.0, 1e-12);
}

TEST(Solid, ATaperedPrismHasTheVolumeAndCentroidOfItsProfile) {
    // a trapezoidal section whose height falls linearly from 0.23 to 0.185 along 1 m
    const std::vector<ProfileStation> stations = {{0.0, 0.32, 0.2, 0.23}, {1.0, 0.32, 0.2, 0.185}};
    const Solid s = profileSolid(stations, "prism");
    // area(x) = (b + t)/2 h(x): integral = (b + t)/2 * mean height
    const double expected = 0.5 * (0.32 + 0.2) * 0.5 * (0.23 + 0.185);
    EXPECT_NEAR(s.moments().volume, expected, 1e-12);
    // centroid along x: integral of x h(x) / integral of h(x)
    const double h0 = 0.23, h1 = 0.185;
    const double xc = (h0 / 2 + (h1 - h0) / 3) / (0.5 * (h0 + h1));
    EXPECT_NEAR(s.moments().centroid.x(), xc, 1e-12);
    EXPECT_NEAR(s.moments().centroid.y(), 0.0, 1e-12);
    EXPECT_TRUE(s.contains(Vec3(0.5, 0.0, 0.2)));
    EXPECT_FALSE(s.contains(Vec3(0.5, 0.0, 0.21)));  // above the tapered top there
    EXPECT_FALSE(s.contains(Vec3(0.5, 0.15, 0.19))); // outside the inclined side
}

TEST(Solid, ATransformedSolidKeepsItsVolume) {
    const Solid box = boxSolid(Vec3(0, 0, 0), Vec3(1, 2, 3), "box");
    const Mat3 r = Eigen::AngleAxisd(0.3, Vec3(1, 1, 0).normalized()).toRotationMatrix();
    const Solid moved = box.transformed(r, Vec3(5, 0, 0));
    EXPECT_NEAR(moved.moments().volume, 6.0, 1e-12);
    EXPECT_LT((moved.moments().centroid - (r * Vec3(0.5, 1, 1.5) + Vec3(5, 0, 0))).norm(), 1e-12);
}

TEST(Solid, AnOpenSurfaceIsRefused) {
    // a square pyramid without its base
    const std::vector<Vec3> v = {{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}, {0.5, 0.5, 1}};
    try {
        Solid(v, {{0, 1, 4}, {1, 2, 4}, {2, 3, 4}, {3, 0, 4}}, "pyramid");
        FAIL() << "an open surface was accepted";
    } catch (const InputError& e) {
        EXPECT_NE(std::string(e.what()).find("pyramid"), std::string::npos) << e.what();
        EXPECT_NE(std::string(e.what()).find("not closed"), std::string::npos) << e.what();
    }
    // with its base it is a solid of volume 1/3
    const Solid closed(v, {{0, 1, 4}, {1, 2, 4}, {2, 3, 4}, {3, 0, 4}, {0, 2, 1}, {0, 3, 2}}, "pyramid");
    EXPECT_NEAR(closed.moments().volume, 1.0 / 3.0, 1e-12);
}

TEST(Solid, AnInconsistentlyOrientedSurfaceIsRefused) {
    const std::vector<Vec3> v = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0, 0, 1}};
    // the tetrahedron with one face flipped
    EXPECT_THROW(Solid(v, {{0, 2, 1}, {0, 1, 3}, {0, 3, 2}, {1, 3, 2}}, "flipped"), InputError);
    // all faces inward is consistent: accepted and turned outward
    const Solid inward(v, {{0, 1, 2}, {0, 3, 1}, {0, 2, 3}, {1, 3, 2}}, "inward");
    EXPECT_NEAR(inward.moments().volume, 1.0 / 6.0, 1e-12);
    const Solid outward(v, {{0, 2, 1}, {0, 1, 3}, {0, 3, 2}, {1, 2, 3}}, "outward");
    EXPECT_NEAR(outward.moments().volume, 1.0 / 6.0, 1e-12);
}

TEST(Solid, MeshFilesAreReadAndCheckedWithTheirName) {
    const auto dir = std::filesystem::temp_directory_path() / ("bdemSolid" + std::to_string(::getpid()));
    std::filesystem::create_directories(dir);
    {
        std::ofstream off(dir / "tet.off");
        off << "OFF\n4 4 0\n0 0 0\n1 0 0\n0 1 0\n0 0 1\n3 0 2 1\n3 0 1 3\n3 0 3 2\n3 1 2 3\n";
        std::ofstream open(dir / "open.off");
        open << "OFF\n4 3 0\n0 0 0\n1 0 0\n0 1 0\n0 0 1\n3 0 2 1\n3 0 1 3\n3 0 3 2\n";
        std::ofstream stl(dir / "tet.stl");
        const char* faces[4][3] = {{"0 0 0", "0 1 0", "1 0 0"}, {"0 0 0", "1 0 0", "0 0 1"},
                                   {"0 0 0", "0 0 1", "0 1 0"}, {"1 0 0", "0 1 0", "0 0 1"}};
        stl << "solid tet\n";
        for (auto& f : faces) {
            stl << "facet normal 0 0 0\nouter loop\n";
            for (auto* p : f) stl << "vertex " << p << "\n";
            stl << "endloop\nendfacet\n";
        }
        stl << "endsolid tet\n";
    }
    EXPECT_NEAR(readSolid(dir / "tet.off").moments().volume, 1.0 / 6.0, 1e-12);
    EXPECT_NEAR(readSolid(dir / "tet.stl").moments().volume, 1.0 / 6.0, 1e-12);
    try {
        readSolid(dir / "open.off");
        FAIL() << "an open mesh was accepted";
    } catch (const InputError& e) {
        EXPECT_NE(std::string(e.what()).find("open.off"), std::string::npos) << e.what();
        EXPECT_NE(std::string(e.what()).find("not closed"), std::string::npos) << e.what();
    }
    EXPECT_THROW(readSolid(dir / "missing.off"), InputError);
    std::filesystem::remove_all(dir);
}
