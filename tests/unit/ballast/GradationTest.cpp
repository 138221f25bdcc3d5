// Gradation sampling and cluster growth.
#include "bdem/ballast/Cluster.h"
#include "bdem/ballast/Gradation.h"
#include "bdem/base/Error.h"
#include "bdem/base/Random.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <numeric>
#include <queue>

using namespace bdem;
using namespace bdem::ballast;

TEST(Gradation, ALargeSampleFollowsTheCurveAndLiesInTheBand) {
    const SieveCurve curve = specialGradeMidline();
    Random rng(7);
    const ClusterRule rule;
    const auto particles = generateClusters(curve, rule, 2600, 2000.0, rng); // two tonnes
    ASSERT_GT(particles.size(), 10000u);
    std::vector<double> sizes, masses;
    for (const auto& p : particles) {
        sizes.push_back(p.sieveSize);
        masses.push_back(2600 * p.volume());
    }
    const auto achieved = achievedPassing(curve, sizes, masses);
    for (std::size_t k = 0; k < curve.size.size(); ++k) {
        EXPECT_GE(achieved[k], curve.lower[k]) << curve.size[k];
        EXPECT_LE(achieved[k], curve.upper[k]) << curve.size[k];
        // the stratified draw holds each interval's share to within one large particle
        EXPECT_NEAR(achieved[k], curve.passing[k], 0.2) << curve.size[k];
    }
    const double total = std::accumulate(masses.begin(), masses.end(), 0.0);
    EXPECT_NEAR(total, 2000.0, 5.0);
}

TEST(Gradation, WithinAnIntervalMassIsSpreadEvenly) {
    // one interval from 20 to 40 mm: the curve is linear in mass there, so half the mass is below 30 mm
    SieveCurve curve;
    curve.size = {0.020, 0.040};
    curve.passing = {0.0, 100.0};
    Random rng(3);
    const auto particles = drawParticlesByMass(curve, 0.010, 2e5, rng, [](double d) { return d; },
                                               [](double d) { return 1e6 * d * d * d; });
    double below = 0, all = 0;
    for (double d : particles) {
        EXPECT_GE(d, 0.020);
        EXPECT_LE(d, 0.040);
        all += d * d * d;
        if (d < 0.030) below += d * d * d;
    }
    ASSERT_GT(all, 0.0);
    EXPECT_NEAR(below / all, 0.5, 0.01);
}

TEST(Gradation, BadCurvesAreRefusedWithTheRowAndRule) {
    SieveCurve c = specialGradeMidline();
    c.passing[2] = 10; // below the previous row
    c.lower.clear();
    c.upper.clear();
    try {
        c.validate("constant/gradation.csv");
        FAIL() << "a decreasing curve was accepted";
    } catch (const InputError& e) {
        EXPECT_NE(std::string(e.what()).find("row 3"), std::string::npos) << e.what();
        EXPECT_NE(std::string(e.what()).find("cannot decrease"), std::string::npos) << e.what();
    }
    c = specialGradeMidline();
    c.passing[1] = 120;
    EXPECT_THROW(c.validate("x"), InputError);
    c = specialGradeMidline();
    c.passing.back() = 99;
    EXPECT_THROW(c.validate("x"), InputError);
    c = specialGradeMidline();
    c.size[3] = c.size[2];
    EXPECT_THROW(c.validate("x"), InputError);
    c = specialGradeMidline();
    c.passing[2] = 70; // outside its band 30-65
    EXPECT_THROW(c.validate("x"), InputError);
}

TEST(Gradation, ReadsACsvAndReportsMalformedLines) {
    const auto path = std::filesystem::temp_directory_path() / "bdemGradationTest.csv";
    std::ofstream(path) << "# sieve curve\nsieve size [mm],passing [%]\n22.4,1.5\n31.5,13\n40,47.5\n50,84.5\n63,100\n";
    const SieveCurve c = readSieveCurve(path);
    ASSERT_EQ(c.size.size(), 5u);
    EXPECT_DOUBLE_EQ(c.size[0], 0.0224);
    std::ofstream(path) << "sieve size [mm],passing [%]\n22.4,1.5x\n";
    EXPECT_THROW(readSieveCurve(path), InputError);
    std::filesystem::remove(path);
    EXPECT_THROW(readSieveCurve(path), InputError);
}

namespace {
void expectWellFormed(const ClusterTemplate& c, int spheres) {
    ASSERT_EQ(static_cast<int>(c.centres.size()), spheres);
    // tangent: no overlap beyond round-off, and every bond joins touching spheres
    for (std::size_t i = 0; i < c.centres.size(); ++i)
        for (std::size_t j = i + 1; j < c.centres.size(); ++j)
            EXPECT_GE((c.centres[i] - c.centres[j]).norm(), 2 * c.radius * (1 - 1e-9));
    for (const auto& [a, b] : c.bonds) EXPECT_NEAR((c.centres[a] - c.centres[b]).norm(), 2 * c.radius, 1e-9 * c.radius);
    // six bonds in the first tetrahedron, three for every later sphere
    EXPECT_EQ(static_cast<int>(c.bonds.size()), 6 + 3 * (spheres - 4));
    // connected through its bonds
    std::vector<std::vector<int>> adjacent(c.centres.size());
    for (const auto& [a, b] : c.bonds) {
        adjacent[a].push_back(b);
        adjacent[b].push_back(a);
    }
    std::vector<bool> seen(c.centres.size(), false);
    std::queue<int> next;
    next.push(0);
    seen[0] = true;
    std::size_t reached = 1;
    while (!next.empty()) {
        const int s = next.front();
        next.pop();
        for (int t : adjacent[s])
            if (!seen[t]) {
                seen[t] = true;
                ++reached;
                next.push(t);
            }
    }
    EXPECT_EQ(reached, c.centres.size());
    Vec3 centroid = Vec3::Zero();
    for (const Vec3& x : c.centres) centroid += x;
    EXPECT_LT(centroid.norm(), 1e-9);
}
} // namespace

TEST(Cluster, GrownClustersAreConnectedTangentAndHaveTheirCount) {
    Random rng(11);
    for (int spheres : {4, 8, 13, 29, 50}) {
        for (int repeat = 0; repeat < 5; ++repeat) {
            ClusterTemplate c = growCluster(spheres, rng);
            expectWellFormed(c, spheres);
            scaleToSieveSize(c, 0.04);
            EXPECT_NEAR(sieveSizeOf(c.centres, c.radius), 0.04, 1e-12);
            expectWellFormed(c, spheres);
        }
    }
    EXPECT_THROW(growCluster(3, rng), InputError);
}

TEST(Cluster, ShapesDifferBySeedAndRepeatForTheSameSeed) {
    Random a(5), b(5), c(6);
    const auto x = growCluster(20, a), y = growCluster(20, b), z = growCluster(20, c);
    EXPECT_EQ(x.centres, y.centres);
    EXPECT_NE(x.centres, z.centres);
}

TEST(Cluster, SphereCountFollowsSize) {
    EXPECT_EQ(spheresForSize(0.016, 0.016, 0.063, 8, 50), 8);
    EXPECT_EQ(spheresForSize(0.063, 0.016, 0.063, 8, 50), 50);
    EXPECT_EQ(spheresForSize(0.0395, 0.016, 0.063, 8, 50), 29);
    EXPECT_EQ(spheresForSize(0.1, 0.016, 0.063, 8, 50), 50);
}

TEST(Cluster, TemplatesSurviveTheStateRoundTrip) {
    Random rng(2);
    std::vector<ClusterTemplate> templates;
    std::vector<double> sizes;
    for (int k = 0; k < 5; ++k) {
        templates.push_back(growCluster(8 + 3 * k, rng));
        scaleToSieveSize(templates.back(), 0.03 + 0.005 * k);
        sizes.push_back(templates.back().sieveSize);
    }
    const core::State state = templatesToState(templates, MaterialSet{});
    const auto back = templatesFromState(state, sizes);
    ASSERT_EQ(back.size(), templates.size());
    for (std::size_t k = 0; k < templates.size(); ++k) {
        ASSERT_EQ(back[k].centres.size(), templates[k].centres.size());
        for (std::size_t s = 0; s < templates[k].centres.size(); ++s)
            EXPECT_LT((back[k].centres[s] - templates[k].centres[s]).norm(), 1e-12);
        EXPECT_EQ(back[k].bonds, templates[k].bonds);
    }
}
