// Mirror planes: a model bounded by one or two planes (x = 0, and y = 0 for a quarter) follows the
// mirror-symmetric full scene it stands for to round-off (free spheres, bonded pairs, a clump the planes
// cut, frictional walls, dashpots), its cut clump carries its share of a symmetric load, a sphere meets
// its own image as it would its mirror twin, the run is the same for any thread count and continues
// bit-identically from a saved state, and the full scene rebuilt from the model continues as the full
// run does. Bad input is refused.
#include "SceneHelpers.h"

#include "bdem/base/Error.h"
#include "bdem/core/MassProperties.h"
#include "bdem/core/State.h"

#include <gtest/gtest.h>

#include <bit>
#include <cmath>
#include <cstdio>

using namespace bdem;
using namespace bdem::test;

namespace {
constexpr double r = 0.005, k = 1e5;
constexpr double bayEnd = 0.045;

core::Settings mirrorSettings(unsigned planes, int threads = 1, double alpha = 0.0) {
    core::Settings s = settings(Vec3(0, 0, -9.81), alpha, threads);
    s.mirrorPlanes = static_cast<int>(planes);
    s.mirrorLower = Vec3::Zero();
    s.mirrorUpper = Vec3(0, bayEnd, 0); // with bit 4: y = 0 and y = bayEnd stand for a period of 2 bayEnd
    return s;
}

/// The masks of the copies of the model that make the full scene (through lower planes), identity first.
std::vector<unsigned> imagesOf(unsigned planes) {
    std::vector<unsigned> out;
    for (unsigned m = 0; m < 8; ++m)
        if ((m & ~planes) == 0) out.push_back(m);
    return out;
}
/// Every image a sphere of the model can meet: through any planes, one per axis.
std::vector<unsigned> allImagesOf(unsigned planes) {
    std::vector<unsigned> out;
    for (unsigned m = 0; m < 64; ++m)
        if ((m & ~planes) == 0 && (m & (m >> 3) & 7u) == 0) out.push_back(m);
    return out;
}

struct Seed {
    std::vector<Vec3> x, v, w;
    std::vector<std::pair<int, int>> bonds;
    std::vector<Vec3> clumpMembers;
};

/// Spheres in the model's part of the box, clear of each other and of every image, moving at random;
/// three bonded pairs; a clump of four members against the plane(s), which the planes cut.
Seed seed(unsigned planes) {
    std::mt19937_64 rng(11);
    Seed s;
    const double yLow = (planes & 2u) ? 0.0 : -0.035;
    const core::Settings geometry = mirrorSettings(planes);
    auto clear = [&](const Vec3& p, double gap) {
        for (unsigned m : allImagesOf(planes)) {
            const core::MirrorImage image(geometry, m);
            for (const Vec3& q : s.x)
                if ((image.point(q) - p).norm() < 2 * r + gap) return false;
            if (m != 0 && (image.point(p) - p).norm() < 2 * r + gap) return false;
            for (const Vec3& q : s.clumpMembers)
                if ((image.point(q) - p).norm() < 2 * r + gap) return false;
        }
        return true;
    };
    for (int a = 0; a < 2; ++a)
        for (int b = 0; b < 2; ++b)
            s.clumpMembers.emplace_back(0.004 + 0.008 * a, (planes & 2u) ? 0.004 + 0.008 * b : -0.004 + 0.012 * b, 0.03);
    while (s.x.size() < 36) {
        const Vec3 p(uniform(rng, 0.0, 0.055), uniform(rng, yLow, (planes & 16u) ? bayEnd : 0.035), uniform(rng, r, 0.07));
        const bool pair = s.bonds.size() < 3 && s.x.size() % 5 == 0;
        const Vec3 partner = p + Vec3(2 * r, 0, 0);
        if (!clear(p, 0.001) || (pair && (!clear(partner, 0.001) || partner.x() > 0.055))) continue;
        Vec3 v(uniform(rng, -1, 1), uniform(rng, -1, 1), uniform(rng, -1, 1));
        // most of the spheres near a plane head for it, so that they meet their images
        if (p.x() < 0.025) v.x() = -std::abs(v.x());
        if ((planes & 2u) && p.y() < 0.02) v.y() = -std::abs(v.y());
        const Vec3 w(uniform(rng, -50, 50), uniform(rng, -50, 50), uniform(rng, -50, 50));
        s.x.push_back(p);
        s.v.push_back(v);
        s.w.push_back(w);
        if (pair) {
            s.x.push_back(partner);
            s.v.push_back(v);
            s.w.push_back(Vec3::Zero());
            s.bonds.emplace_back(static_cast<int>(s.x.size()) - 2, static_cast<int>(s.x.size()) - 1);
        }
    }
    return s;
}

struct Scene {
    int clump = -1;
    std::size_t seeds = 0;
};

/// The full symmetric scene (every image of the seed, then the whole clump), or the model with the
/// mirror planes (the seed and the clump's part). The seed's spheres come first in both.
Scene build(core::Simulation& sim, unsigned planes, bool model, int threads = 1, double alpha = 0.0) {
    const Seed s = seed(planes);
    core::Settings settings = mirrorSettings(model ? planes : 0u, threads, alpha);
    if (!model && (planes & 16u)) {
        // two planes on y stand for a period of twice their distance
        settings.periodicAxis = 1;
        settings.periodicOrigin = -bayEnd;
        settings.periodicLength = 2 * bayEnd;
    }
    sim.setSettings(settings);
    const core::Settings geometry = mirrorSettings(planes);
    const int m = sim.addMaterial(material(k, k, 0.4, 2600.0, 0.6));
    const core::WallMaterial wall = wallMaterial(k, k, 0.3, 0.6);
    sim.addPlane("floor", Vec3::Zero(), Vec3::UnitZ(), wall);
    sim.addPlane("roof", Vec3(0, 0, 0.09), -Vec3::UnitZ(), wall);
    sim.addPlane("right", Vec3(0.065, 0, 0), -Vec3::UnitX(), wall);
    if (!(planes & 16u)) sim.addPlane("back", Vec3(0, bayEnd, 0), -Vec3::UnitY(), wall);
    if (!model) sim.addPlane("left", Vec3(-0.065, 0, 0), Vec3::UnitX(), wall);
    if ((!model || !(planes & 2u)) && !(planes & 16u)) sim.addPlane("front", Vec3(0, -bayEnd, 0), Vec3::UnitY(), wall);
    Scene scene;
    scene.seeds = s.x.size();
    for (unsigned image : model ? std::vector<unsigned>{0u} : imagesOf(planes)) {
        const core::MirrorImage t(geometry, image);
        const int first = static_cast<int>(sim.sphereCount());
        for (std::size_t i = 0; i < s.x.size(); ++i) {
            const int id = sim.addSphere(t.point(s.x[i]), r, m, t.vector(s.v[i]), static_cast<int>(i));
            sim.setSphereVelocity(id, t.vector(s.v[i]), t.pseudoVector(s.w[i]));
        }
        for (auto [a, b] : s.bonds) sim.addBond(first + a, first + b, core::BondStrength{0.4, 0.4});
    }
    std::vector<Vec3> members;
    for (unsigned image : imagesOf(planes))
        for (const Vec3& x : s.clumpMembers) members.push_back(core::MirrorImage(geometry, image).point(x));
    const std::vector<double> radii(members.size(), r);
    const core::MassProperties whole = core::sphereUnionMassProperties(members, radii, 2600.0);
    // the model's part: its share of the mass and inertia, about the whole body's centroid
    const double parts = static_cast<double>(imagesOf(planes).size());
    core::MassProperties part = whole;
    part.mass /= parts;
    part.inertia /= parts;
    part.volume /= parts;
    if (model) {
        scene.clump = sim.addClump(s.clumpMembers, std::vector<double>(s.clumpMembers.size(), r), m, &part, 99);
        sim.setClumpMirrorCut(scene.clump, planes & 7u);
    } else {
        scene.clump = sim.addClump(members, radii, m, &whole, 99);
    }
    // a symmetric motion: down, and about x when only x = 0 cuts it
    sim.setClumpVelocity(scene.clump, Vec3(0, 0, -0.3), (planes & 2u) ? Vec3::Zero() : Vec3(8.0, 0, 0));
    sim.setTimeStep(1e-5);
    return scene;
}

/// For each sphere of `rebuilt`, the sphere of `full` nearest to it (the same spheres in another order),
/// and the largest distance between twins.
std::pair<std::vector<std::size_t>, double> twinsByPosition(const core::Simulation& rebuilt, const core::Simulation& full) {
    std::vector<std::size_t> twin(rebuilt.sphereCount());
    double worst = 0;
    for (std::size_t s = 0; s < rebuilt.sphereCount(); ++s) {
        double best = INFINITY;
        for (std::size_t q = 0; q < full.sphereCount(); ++q) {
            const double gap = (rebuilt.positions()[s] - full.positions()[q]).norm();
            if (gap < best) {
                best = gap;
                twin[s] = q;
            }
        }
        worst = std::max(worst, best);
    }
    return {twin, worst};
}

double largestGap(const core::Simulation& rebuilt, const core::Simulation& full, const std::vector<std::size_t>& twin) {
    double worst = 0;
    for (std::size_t s = 0; s < rebuilt.sphereCount(); ++s)
        worst = std::max(worst, (rebuilt.positions()[s] - full.positions()[twin[s]]).norm());
    return worst;
}

} // namespace

TEST(Mirror, ASphereMeetsItsOwnImageAsItWouldItsMirrorTwin) {
    // two spheres flying at each other across x = 0, spinning and sliding symmetrically, on a floor;
    // the model has one of them and the plane
    auto run = [](bool model, core::Simulation& sim) {
        sim.setSettings(mirrorSettings(model ? 1u : 0u));
        const int m = sim.addMaterial(material(k, k, 0.5, 2600.0, 0.5));
        sim.addPlane("floor", Vec3::Zero(), Vec3::UnitZ(), wallMaterial(k, k, 0.5, 0.5));
        const int a = sim.addSphere(Vec3(0.008, 0, r), r, m);
        sim.setSphereVelocity(a, Vec3(-0.6, 0.3, 0), Vec3(20, -10, 30));
        if (!model) {
            const int b = sim.addSphere(Vec3(-0.008, 0, r), r, m);
            sim.setSphereVelocity(b, Vec3(0.6, 0.3, 0), Vec3(20, 10, -30));
        }
        sim.setTimeStep(2e-6);
        std::size_t touching = 0;
        for (int n = 0; n < 400; ++n) {
            sim.step(10);
            touching += sim.contactStatistics().sphereContacts + sim.contactStatistics().mirrorContacts;
        }
        return touching;
    };
    core::Simulation model, full;
    const std::size_t modelTouches = run(true, model), fullTouches = run(false, full);
    EXPECT_GT(modelTouches, 5u) << "the sphere never met its image";
    EXPECT_EQ(modelTouches, fullTouches);
    EXPECT_LT((model.positions()[0] - full.positions()[0]).norm(), 1e-13);
    EXPECT_LT((model.velocities()[0] - full.velocities()[0]).norm(), 1e-11);
    EXPECT_LT((model.angularVelocities()[0] - full.angularVelocities()[0]).norm(), 1e-8);
    // the model holds half of the scene: half its energies, and its own ledger closes
    const core::EnergyLedger half = model.energy(), whole = full.energy();
    EXPECT_NEAR(2 * half.kinetic, whole.kinetic, 1e-9 * whole.kinetic);
    EXPECT_NEAR(2 * half.dashpotDissipated, whole.dashpotDissipated, 1e-9 * whole.dashpotDissipated);
    EXPECT_GT(half.dashpotDissipated, 0.0);
    std::printf("ledger residual: model %.3g J of %.3g J, full %.3g J of %.3g J\n", half.residual(), half.initialTotal,
                whole.residual(), whole.initialTotal);
    EXPECT_NEAR(2 * half.residual(), whole.residual(), 1e-9 * whole.initialTotal);
}

TEST(Mirror, AHalfModelFollowsItsSymmetricFullScene) {
    for (unsigned planes : {1u, 3u, 19u}) {
        SCOPED_TRACE(planes == 1u ? "half (x = 0)" : planes == 3u ? "quarter (x = 0 and y = 0)" : "quarter bay (x = 0, y = 0, y = L/2)");
        core::Simulation model, full;
        const Scene m = build(model, planes, true), f = build(full, planes, false);
        std::size_t mirrorContacts = 0;
        double worst = 0;
        for (int n = 0; n < 500; ++n) {
            model.step(10);
            full.step(10);
            mirrorContacts += model.contactStatistics().mirrorContacts;
            for (std::size_t s = 0; s < m.seeds; ++s)
                worst = std::max(worst, (model.positions()[s] - full.positions()[s]).norm());
        }
        // the clump's part moves as the same members of the whole body (they come first in it)
        const std::size_t fullMembers = full.sphereCount() - 4 * imagesOf(planes).size();
        for (std::size_t q = 0; q < 4; ++q)
            worst = std::max(worst, (model.positions()[m.seeds + q] - full.positions()[fullMembers + q]).norm());
        std::printf("mirror planes %u: %zu mirror contacts seen, largest position gap %.3g m over 5000 steps\n", planes,
                    mirrorContacts, worst);
        EXPECT_GT(mirrorContacts, 10u) << "the scene never used the mirror";
        EXPECT_LT(worst, 1e-9);
        EXPECT_LT((model.clumpVelocity(m.clump) - full.clumpVelocity(f.clump)).norm(), 1e-8);
        EXPECT_LT((model.clumpAngularVelocity(m.clump) - full.clumpAngularVelocity(f.clump)).norm(), 1e-6);
        EXPECT_NEAR(model.clumpForce(m.clump).z() * static_cast<double>(imagesOf(planes).size()),
                    full.clumpForce(f.clump).z(), 1e-6 * (1.0 + std::abs(full.clumpForce(f.clump).z())));
        EXPECT_EQ(model.brokenInTension() + model.brokenInShear(),
                  (full.brokenInTension() + full.brokenInShear()) / imagesOf(planes).size());
        const core::EnergyLedger e = model.energy(), ef = full.energy();
        std::printf("ledger residual: model %.3g J of %.3g J, full %.3g J of %.3g J\n", e.residual(), e.initialTotal,
                    ef.residual(), ef.initialTotal);
        // the model's ledger is its share of the full scene's, residual (from the dashpots and friction) included
        const double parts = static_cast<double>(imagesOf(planes).size());
        EXPECT_NEAR(parts * e.residual(), ef.residual(), 1e-6 * std::abs(ef.initialTotal));
        EXPECT_NEAR(parts * e.frictionDissipated, ef.frictionDissipated, 1e-6 * ef.frictionDissipated);
        EXPECT_NEAR(parts * e.kinetic, ef.kinetic, 1e-6 * ef.kinetic);
    }
}

TEST(Mirror, TheHalfSleeperCarriesHalfTheLoad) {
    // a bar of spheres (the sleeper) on a layer of spheres on the floor, pressed down by a load at its
    // middle; damped to rest. The model has the half at x >= 0 and half the load.
    auto build = [](core::Simulation& sim, bool model) {
        sim.setSettings(mirrorSettings(model ? 1u : 0u, 1, 0.7));
        const int m = sim.addMaterial(material(k, k, 0.5));
        sim.addPlane("floor", Vec3::Zero(), Vec3::UnitZ(), wallMaterial(k, k, 0.5));
        // ballast: a row of spheres under the bar, symmetric about x = 0
        for (int i = 0; i < 6; ++i) {
            const double x = 0.0052 + 0.0104 * i;
            sim.addSphere(Vec3(x, 0, r), r, m);
            if (!model) sim.addSphere(Vec3(-x, 0, r), r, m);
        }
        // the bar's spheres a quarter spacing out from the row's: the contacts lean, and push the half bar
        // along x, which the plane holds
        std::vector<Vec3> members;
        for (int i = 0; i < 6; ++i) {
            const double x = 0.0078 + 0.0104 * i;
            members.emplace_back(x, 0, 2.8 * r);
            if (!model) members.emplace_back(-x, 0, 2.8 * r);
        }
        std::vector<Vec3> whole;
        for (int i = 0; i < 6; ++i) {
            whole.emplace_back(0.0078 + 0.0104 * i, 0, 2.8 * r);
            whole.emplace_back(-0.0078 - 0.0104 * i, 0, 2.8 * r);
        }
        core::MassProperties props = core::sphereUnionMassProperties(whole, std::vector<double>(whole.size(), r), 2600.0);
        const double load = 2.0; // [N] on the whole bar
        if (model) {
            props.mass /= 2;
            props.inertia /= 2;
        }
        const int c = sim.addClump(members, std::vector<double>(members.size(), r), m, &props);
        if (model) sim.setClumpMirrorCut(c, 1u);
        sim.setClumpExternalLoad(c, Vec3(0, 0, model ? -load / 2 : -load), Vec3::Zero());
        sim.setTimeStep(1e-5);
        sim.step(20000);
        return std::pair{c, props.mass * 9.81 + (model ? load / 2 : load)};
    };
    core::Simulation model, full;
    const auto [cm, expectedModel] = build(model, true);
    const auto [cf, expectedFull] = build(full, false);
    const double modelReaction = model.clumpForce(cm).z(), fullReaction = full.clumpForce(cf).z();
    std::printf("vertical reaction: half model %.9g N, full %.9g N (weight + load %.9g N)\n", modelReaction, fullReaction,
                expectedFull);
    EXPECT_NEAR(2 * modelReaction, fullReaction, 1e-6 * fullReaction);
    EXPECT_NEAR(fullReaction, expectedFull, 0.01 * expectedFull) << "the bar is not at rest";
    EXPECT_NEAR(modelReaction, expectedModel, 0.01 * expectedModel);
    EXPECT_EQ(model.clumpVelocity(cm).x(), 0.0);
    // the plane holds the half bar across it: that is no imbalance, so both are at rest by the ratio
    std::printf("unbalanced-force ratio: half model %.3g, full %.3g\n", model.unbalancedForceRatio(),
                full.unbalancedForceRatio());
    EXPECT_LT(model.unbalancedForceRatio(), 1e-3);
    EXPECT_LT(model.particleUnbalancedForceRatio(), 1e-3);
}

TEST(Mirror, AContactWithItsOwnImageSetsTheSpectralStepOfTheTwinPair) {
    core::Simulation sim;
    sim.setSettings(mirrorSettings(1u));
    const int m = sim.addMaterial(material(k, k, 0.5));
    sim.addSphere(Vec3(0.9 * r, 0, 0.1), r, m); // overlapping its image by 0.2 r
    core::Settings s = sim.saveState().settings;
    s.gravity = Vec3::Zero();
    sim.setSettings(s);
    const core::SpectralStep step = sim.spectralTimeStep(200, 1e-10);
    const double mass = sim.sphereMass(0);
    // the mirror twins' normal mode: 2 k / m (their shear modes see no relative motion at the contact)
    EXPECT_NEAR(step.largestEigenvalue, 2 * k / mass, 1e-6 * 2 * k / mass);
    EXPECT_LE(sim.criticalTimeStep(), step.criticalStep * (1 + 1e-12)) << "the bound is above the spectral limit";
}

TEST(Mirror, SameForOneAndTwoThreadsAndContinuesFromASavedState) {
    core::Simulation one, two;
    build(one, 3u, true, 1);
    build(two, 3u, true, 2);
    one.step(1500);
    two.step(1500);
    ASSERT_GT(one.mirrorPairCount(), 0u);
    for (std::size_t s = 0; s < one.sphereCount(); ++s) ASSERT_EQ(one.positions()[s], two.positions()[s]) << "sphere " << s;
    core::Simulation resumed;
    resumed.loadState(one.saveState());
    one.step(1000);
    resumed.step(1000);
    for (std::size_t s = 0; s < one.sphereCount(); ++s) ASSERT_EQ(one.positions()[s], resumed.positions()[s]) << "sphere " << s;
    EXPECT_EQ(one.energy().residual(), resumed.energy().residual());
}

TEST(Mirror, TheFullSceneRebuiltFromTheModelContinuesAsTheFullRun) {
    for (unsigned planes : {1u, 3u, 19u}) {
        SCOPED_TRACE(planes);
        core::Simulation model, full;
        build(model, planes, true);
        build(full, planes, false);
        model.step(1500);
        full.step(1500);
        core::Simulation rebuilt;
        rebuilt.loadState(core::mirroredToFull(model.saveState()));
        ASSERT_EQ(rebuilt.sphereCount(), full.sphereCount());
        ASSERT_EQ(rebuilt.clumpCount(), full.clumpCount());
        ASSERT_EQ(rebuilt.bonds().size(), full.bonds().size());
        const auto [twin, atRebuild] = twinsByPosition(rebuilt, full);
        EXPECT_LT(atRebuild, 1e-9);
        EXPECT_NEAR(rebuilt.clumpMass(0), full.clumpMass(0), 1e-12 * full.clumpMass(0));
        rebuilt.step(1500);
        full.step(1500);
        const double worst = largestGap(rebuilt, full, twin);
        std::printf("mirror planes %u: full scene from the model, 1500 steps on: largest gap %.3g m\n", planes, worst);
        EXPECT_LT(worst, 1e-8);
    }
}

TEST(Mirror, AModelUnfoldedAtSomeOfItsPlanesContinuesAsTheFullRun) {
    // the quarter of a periodic bay unfolded at the centreline only (the lateral push's half bay), or at
    // the two ends only; the corner model unfolded at one of its planes
    struct Case {
        unsigned planes, unfold;
    };
    for (const Case& c : {Case{19u, 1u}, Case{19u, 18u}, Case{3u, 2u}}) {
        SCOPED_TRACE(std::to_string(c.planes) + " unfolded at " + std::to_string(c.unfold));
        core::Simulation model, full;
        build(model, c.planes, true);
        build(full, c.planes, false);
        const unsigned stays = c.planes & ~c.unfold;
        // unfolded while a sphere touches an image through a plane that stays, so that the contact's
        // state is carried over
        const auto touchingThroughAPlaneThatStays = [&] {
            for (const core::Simulation::ImageContact& contact : model.imageContacts())
                for (int axis = 0; axis < 3; ++axis)
                    if ((stays & (9u << axis)) && contact.image.sign[axis] < 0) return true;
            return false;
        };
        std::int64_t steps = 0;
        do {
            model.step(50);
            steps += 50;
        } while (steps < 1500 || (!touchingThroughAPlaneThatStays() && steps < 20000));
        EXPECT_TRUE(touchingThroughAPlaneThatStays());
        full.step(steps);
        core::Simulation partly;
        partly.loadState(core::unfoldMirrorPlanes(model.saveState(), c.unfold));
        EXPECT_EQ(static_cast<unsigned>(partly.settings().mirrorPlanes), stays);
        EXPECT_EQ(partly.sphereCount(), model.sphereCount() * (std::size_t{1} << std::popcount(c.unfold & 7u)));
        EXPECT_EQ(partly.clumpMirrorCut(0), (c.planes & 7u) & stays) << "the planes that stay still cut the clump";
        const double shareOfTheWhole = 1.0 / static_cast<double>(1u << std::popcount((c.planes & 7u) & stays));
        EXPECT_NEAR(partly.clumpMass(0), shareOfTheWhole * full.clumpMass(0), 1e-12 * full.clumpMass(0));
        partly.step(1500);
        full.step(1500);
        // unfolded the rest of the way, it is the full run's scene
        core::Simulation rebuilt;
        rebuilt.loadState(core::mirroredToFull(partly.saveState()));
        ASSERT_EQ(rebuilt.sphereCount(), full.sphereCount());
        const double worst = twinsByPosition(rebuilt, full).second;
        std::printf("mirror planes %u unfolded at %u, 1500 steps on: largest gap to the full run %.3g m\n", c.planes, c.unfold, worst);
        EXPECT_LT(worst, 1e-8);
    }
    core::Simulation model;
    build(model, 19u, true);
    model.step(10);
    EXPECT_THROW(core::unfoldMirrorPlanes(model.saveState(), 2u), InputError) << "one plane of a periodic pair";
}

TEST(Mirror, BadPlanesAreRefused) {
    {
        core::Simulation sim;
        core::Settings s = mirrorSettings(2u);
        s.periodicAxis = 1;
        s.periodicLength = 0.1;
        EXPECT_THROW(sim.setSettings(s), InputError) << "a mirror across the periodic axis";
    }
    {
        core::Simulation sim;
        core::Settings s = mirrorSettings(1u | 8u);
        s.mirrorUpper = Vec3(-0.01, 0, 0);
        EXPECT_THROW(sim.setSettings(s), InputError) << "an upper plane below the lower one";
    }
    {
        core::Simulation sim;
        core::Settings s = mirrorSettings(1u | 8u);
        s.mirrorUpper = Vec3(0.015, 0, 0);
        sim.setSettings(s);
        const int m = sim.addMaterial(material(k, k, 0.5));
        sim.addSphere(Vec3(0.007, 0, 0.1), r, m);
        EXPECT_THROW(sim.setTimeStep(1e-6), InputError) << "two planes on one axis closer than two neighbour reaches";
    }
    {
        core::Simulation sim;
        sim.setSettings(mirrorSettings(1u));
        const int m = sim.addMaterial(material(k, k, 0.5));
        sim.addSphere(Vec3(-0.001, 0, 0.1), r, m);
        try {
            sim.setTimeStep(1e-6);
            ADD_FAILURE() << "a sphere beyond the plane was accepted";
        } catch (const InputError& e) {
            EXPECT_NE(std::string(e.what()).find("position.x"), std::string::npos) << e.what();
        }
    }
    {
        core::Simulation sim;
        sim.setSettings(mirrorSettings(1u));
        const int m = sim.addMaterial(material(k, k, 0.5));
        const int c = sim.addClump({Vec3(0.004, 0, 0.1)}, {r}, m);
        sim.setClumpMirrorCut(c, 2u);
        EXPECT_THROW(sim.setTimeStep(1e-6), InputError) << "a clump cut by a plane the run does not have";
    }
}
