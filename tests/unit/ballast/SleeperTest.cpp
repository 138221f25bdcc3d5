// The sleeper solid from its profile, its sphere lattice, the record that follows it, and the void
// regions of the named support cases.
#include "bdem/ballast/SleeperPlacement.h"
#include "bdem/base/Error.h"
#include "bdem/core/State.h"

#include <gtest/gtest.h>

#include <cmath>

using namespace bdem;
using namespace bdem::ballast;

namespace {
/// A sleeper clump in an engine state, recorded as placeSleeper records it.
struct PlacedSleeper {
    core::State state;
    SleeperRecord record;
};

PlacedSleeper placeProfile(const SleeperProfile& profile, const Vec3& offset) {
    const geometry::Solid solid = sleeperSolid(profile, "test").transformed(core::Mat3::Identity(), offset);
    core::Simulation sim;
    core::Material concrete{"sleeper", 5e7, 5e7, 0.5, 2800.0, 1.0, 1.0};
    const int m = sim.addMaterial(concrete);
    const auto centres = sleeperSphereCentres(solid, 0.02, 1.0);
    core::MassProperties props;
    props.volume = solid.moments().volume;
    props.mass = 2800 * props.volume;
    props.centroid = solid.moments().centroid;
    props.inertia = 2800 * solid.moments().inertia;
    sim.addClump(centres, std::vector<double>(centres.size(), 0.02), m, &props, -1);
    PlacedSleeper out{sim.saveState(), {}};
    out.record.clump = 0;
    out.record.sphereRadius = 0.02;
    out.record.vertices = solid.vertices();
    out.record.triangles = solid.triangles();
    out.record.centroidAtCreation = out.state.clumpPosition[0];
    out.record.orientationAtCreation = out.state.clumpOrientation[0];
    return out;
}
} // namespace

TEST(Sleeper, TheTypeThreeProfileHasTheVolumeOfItsStations) {
    const SleeperProfile p;
    const geometry::Solid s = sleeperSolid(p, "test");
    // section area is (base + top)/2 * height; height piecewise linear along x
    const double mean = 0.5 * (p.baseWidth + p.topWidth);
    const double rail = 2 * (0.5 * p.length - (p.railSeat - p.fastenerOffset)) * p.railSeatHeight;
    const double taper = 2 * ((p.railSeat - p.fastenerOffset) - 0.5 * p.centreLength) * 0.5 * (p.railSeatHeight + p.centreHeight);
    const double centre = p.centreLength * p.centreHeight;
    EXPECT_NEAR(s.moments().volume, mean * (rail + taper + centre), 1e-12);
    EXPECT_NEAR(s.moments().centroid.x(), 0.0, 1e-12);
    EXPECT_NEAR(s.moments().centroid.y(), 0.0, 1e-12);
    EXPECT_NEAR(s.lower().z(), 0.0, 0.0);
    EXPECT_NEAR(s.upper().z(), p.railSeatHeight, 1e-15);
    const auto f = fastenerPoints(p);
    ASSERT_EQ(f.size(), 4u);
    EXPECT_NEAR(f[0].x(), -0.87, 1e-12);
    EXPECT_NEAR(f[3].x(), 0.87, 1e-12);
}

TEST(Sleeper, ProfileKeysThatDoNotFitAreRefused) {
    SleeperProfile p;
    p.centreLength = 1.4; // reaches past the inner fasteners
    EXPECT_THROW(sleeperSolid(p, "constant/sleeper"), InputError);
    p = SleeperProfile{};
    p.railSeat = 1.25; // the outer fastener beyond the end
    EXPECT_THROW(sleeperSolid(p, "constant/sleeper"), InputError);
    p = SleeperProfile{};
    p.topWidth = 0.4;
    EXPECT_THROW(sleeperSolid(p, "constant/sleeper"), InputError);
}

TEST(Sleeper, TheSphereLatticeFillsTheSolidFromItsBase) {
    const geometry::Solid s = sleeperSolid(SleeperProfile{}, "test");
    const double r = 0.02;
    const auto centres = sleeperSphereCentres(s, r, 1.0);
    ASSERT_GT(centres.size(), 1000u);
    double lowest = INFINITY, xMin = INFINITY, xMax = -INFINITY;
    for (const Vec3& c : centres) {
        EXPECT_TRUE(s.contains(c));
        EXPECT_GE(s.distanceToSurface(c), r * (1 - 1e-9));
        lowest = std::min(lowest, c.z());
        xMin = std::min(xMin, c.x());
        xMax = std::max(xMax, c.x());
    }
    EXPECT_NEAR(lowest, r, 1e-12);      // the bottom layer rests on the base plane
    EXPECT_NEAR(xMin, -1.3 + r, 1e-12); // and the outermost touch the ends
    EXPECT_NEAR(xMax, 1.3 - r, 1e-12);
}

TEST(Sleeper, TheRecordFollowsTheClump) {
    PlacedSleeper placed = placeProfile(SleeperProfile{}, Vec3(0, 0.3, 0.35));
    EXPECT_NEAR(placed.record.baseLevel(placed.state), 0.35, 1e-12);
    std::map<std::string, std::vector<double>> numbers;
    storeSleeper(placed.record, numbers);
    const SleeperRecord back = loadSleeper(numbers, "test");
    // move the clump: the solid comes along
    placed.state.clumpPosition[0] += Vec3(0.01, 0, -0.002);
    EXPECT_NEAR(back.baseLevel(placed.state), 0.348, 1e-12);
    EXPECT_NEAR(back.solid(placed.state).lower().x(), -1.29, 1e-12);
    EXPECT_THROW(loadSleeper({}, "stages/packBed"), InputError);
}

TEST(Sleeper, TheFastestPointSpeedIsTheSolidsExactly) {
    PlacedSleeper placed = placeProfile(SleeperProfile{}, Vec3(0, 0.3, 0.35));
    core::State& s = placed.state;
    s.clumpOrientation[0] = core::Quat(Eigen::AngleAxisd(0.3, Vec3(0.2, 1, 0.5).normalized()));
    const SleeperRecord& sleeper = placed.record;
    const geometry::Solid solid = sleeper.solid(s);
    const Vec3 centre = s.clumpPosition[0];
    auto fastest = [&](const Vec3& v, const Vec3& w) { return sleeper.fastestPointSpeed(centre, s.clumpOrientation[0], v, w); };

    // a translation moves every point alike
    EXPECT_NEAR(fastest(Vec3(0, 0, -0.002), Vec3::Zero()), 0.002, 1e-15);

    // sinking and spinning about an oblique axis: the points of the solid, sampled on a grid, never move
    // faster, and the grid's fastest falls short only by the spin times how far it stays from the corners
    const Vec3 v(0.0005, 0, -0.002), w(0.003, -0.008, 0.005);
    const double spacing = 0.02;
    double sampled = 0;
    const Vec3 lo = solid.lower(), hi = solid.upper();
    for (double x = lo.x(); x <= hi.x(); x += spacing)
        for (double y = lo.y(); y <= hi.y(); y += spacing)
            for (double z = lo.z(); z <= hi.z(); z += spacing) {
                const Vec3 p(x, y, z);
                if (solid.contains(p)) sampled = std::max(sampled, (v + w.cross(p - centre)).norm());
            }
    const double exact = fastest(v, w);
    EXPECT_LE(sampled, exact + 1e-15);
    EXPECT_GE(sampled, exact - w.norm() * spacing * std::sqrt(3.0));

    // a roll about the long axis moves the section's corners, not the ends 1.3 m away: the bound
    // |v| + |w| r with r the farthest vertex is far above it
    const Vec3 longAxis = s.clumpOrientation[0] * Vec3::UnitX();
    double reach = 0;
    for (const Vec3& p : solid.vertices()) reach = std::max(reach, (p - centre).norm());
    const double roll = fastest(Vec3::Zero(), 0.005 * longAxis);
    EXPECT_GT(reach, 1.2);
    EXPECT_LT(roll, 0.005 * 0.3);
    EXPECT_GT(roll, 0.005 * 0.1);
}

TEST(Sleeper, NamedCasesRemoveTheirLengthsUnderTheSleeper) {
    const PlacedSleeper placed = placeProfile(SleeperProfile{}, Vec3(0, 0.3, 0.35));
    const struct {
        const char* name;
        std::size_t regions;
    } cases[] = {{"normal", 0}, {"endsHanging", 2}, {"middleHanging", 1}, {"endsAndMiddleHanging", 3}};
    for (const auto& c : cases) {
        const auto voids = namedVoids(c.name, 0.8, 0.05, 0.0, placed.record, placed.state);
        ASSERT_EQ(voids.size(), c.regions) << c.name;
        double length = 0;
        for (const auto& v : voids) {
            length += v.solid.upper().x() - v.solid.lower().x();
            EXPECT_NEAR(v.solid.lower().z(), 0.30, 1e-12);
            EXPECT_NEAR(v.solid.upper().y() - v.solid.lower().y(), 0.32, 1e-12); // the base width
            EXPECT_GE(v.solid.lower().x(), -1.3 - 1e-12);
            EXPECT_LE(v.solid.upper().x(), 1.3 + 1e-12);
        }
        if (c.regions > 0) {
            EXPECT_NEAR(length, 0.8, 1e-12) << c.name;
        }
    }
    const auto ends = namedVoids("endsHanging", 0.8, 0.05, 0.0, placed.record, placed.state);
    EXPECT_NEAR(ends[0].solid.lower().x(), -1.3, 1e-12);
    EXPECT_NEAR(ends[0].solid.upper().x(), -0.9, 1e-12);
    try {
        namedVoids("middle", 0.8, 0.05, 0.0, placed.record, placed.state);
        FAIL() << "an unknown case was accepted";
    } catch (const InputError& e) {
        const std::string what = e.what();
        for (const std::string& n : supportCaseNames()) EXPECT_NE(what.find(n), std::string::npos) << what;
    }
}

TEST(Sleeper, BaseSupportCountsContactsPerBin) {
    std::vector<SleeperContact> contacts = {
        {Vec3(-0.95, 0, 0), Vec3(0, 0, 5), SleeperFace::Base, 1},
        {Vec3(-0.91, 0, 0), Vec3(0, 0, 3), SleeperFace::Base, 2},
        {Vec3(0.5, 0, 0), Vec3(1, 0, 0), SleeperFace::Crib, 3}, // not the base
        {Vec3(0.99, 0, 0), Vec3(0, 0, 2), SleeperFace::Base, 4},
    };
    const BaseSupport s = baseSupport(contacts, -1.0, 1.0, 0.5);
    ASSERT_EQ(s.bins.size(), 4u);
    EXPECT_EQ(s.bins[0].contacts, 2);
    EXPECT_NEAR(s.bins[0].verticalForce, 8.0, 1e-12);
    EXPECT_EQ(s.bins[3].contacts, 1);
    EXPECT_NEAR(s.coverage, 0.5, 1e-12);
    EXPECT_NEAR(s.unsupportedLength, 1.0, 1e-12);
}
