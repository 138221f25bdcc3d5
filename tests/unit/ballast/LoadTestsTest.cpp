// The load-test library: the fastener load formula and table, the cyclic run's load assembly in a
// quasi-static check (the floor carries weight plus load), a tilting load's torque, resume from a
// checkpoint, the lateral split summing to the push force, and the breakage zones and cycle counts.
#include "bdem/ballast/Breakage.h"
#include "bdem/ballast/LoadTests.h"
#include "bdem/ballast/Sleeper.h"
#include "bdem/base/Error.h"

#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <map>
#include <numbers>

using namespace bdem;
using namespace bdem::ballast;

namespace {

/// A small slab sleeper (0.2 x 0.06 x 0.04 m) of spheres resting on a floor plane, recorded as
/// placeSleeper records it, with four fasteners on its top.
struct SlabOnFloor {
    core::State state;
    SleeperRecord record;
};

SlabOnFloor slabOnFloor(bool withPairs = false);

/// The slab with a bonded pair of spheres (a two-sphere ballast particle) resting on the floor beyond
/// each of its ends: the pair at x < 0 is group 1 (spheres left, left + 1), the other group 2.
struct SlabAndPairs {
    SlabOnFloor scene;
    int left = -1, right = -1;
};

SlabAndPairs slabAndPairs() {
    SlabAndPairs out{slabOnFloor(true), -1, -1};
    out.left = static_cast<int>(out.scene.state.radius.size()) - 4;
    out.right = out.left + 2;
    return out;
}

SlabOnFloor slabOnFloor(bool withPairs) {
    const double r = 0.01;
    const geometry::Solid solid = geometry::boxSolid(Vec3(-0.1, -0.03, 0), Vec3(0.1, 0.03, 0.04), "slab");
    core::Simulation sim;
    core::Settings settings;
    settings.stiffnessConvention = core::StiffnessConvention::PerContact;
    sim.setSettings(settings);
    const int m = sim.addMaterial(core::Material{"sleeper", 1e6, 1e6, 0.5, 2800.0, 1.0, 1.0});
    core::WallMaterial wall;
    wall.name = "floor";
    wall.normalStiffness = 1e6;
    wall.shearStiffness = 1e6;
    wall.friction = 0.5;
    sim.addPlane("floor", Vec3::Zero(), Vec3::UnitZ(), wall);
    const auto centres = sleeperSphereCentres(solid, r, 1.0);
    core::MassProperties props;
    props.volume = solid.moments().volume;
    props.mass = 2800 * props.volume;
    props.centroid = solid.moments().centroid;
    props.inertia = 2800 * solid.moments().inertia;
    sim.addClump(centres, std::vector<double>(centres.size(), r), m, &props, -1);
    if (withPairs) {
        const int ballast = sim.addMaterial(core::Material{"ballast", 1e6, 1e6, 0.5, 2600.0, 1.0, 1.0});
        for (int side = 0; side < 2; ++side) {
            const double x = side == 0 ? -0.15 : 0.15;
            const int a = sim.addSphere(Vec3(x, -r, r), r, ballast, Vec3::Zero(), side + 1);
            const int b = sim.addSphere(Vec3(x, r, r), r, ballast, Vec3::Zero(), side + 1);
            sim.addBond(a, b, core::BondStrength{1e30, 1e30});
        }
    }
    SlabOnFloor out{sim.saveState(), {}};
    out.record.clump = 0;
    out.record.sphereRadius = r;
    out.record.vertices = solid.vertices();
    out.record.triangles = solid.triangles();
    out.record.fasteners = {Vec3(-0.08, -0.01, 0.04), Vec3(-0.08, 0.01, 0.04), Vec3(0.08, -0.01, 0.04), Vec3(0.08, 0.01, 0.04)};
    out.record.centroidAtCreation = out.state.clumpPosition[0];
    out.record.orientationAtCreation = out.state.clumpOrientation[0];
    return out;
}

class KeepNothing : public CyclicOutput {
public:
    void snapshot(int, const core::Simulation&) override { ++snapshots; }
    void checkpoint(int cycle, const core::State& state, const CyclicRecord& record) override {
        if (cycle == 1) {
            saved = state;
            savedRecord = record;
        }
    }
    int snapshots = 0;
    core::State saved;
    CyclicRecord savedRecord;
};

CyclicSettings staticLoad(double perFastener) {
    CyclicSettings s;
    s.load = FastenerLoad::table({0.0, 0.02, 10.0}, {0.0, -perFastener, -perFastener});
    s.frequency = 5;
    s.cycles = 2;
    s.damping = 0.7;
    s.samplesPerCycle = 10;
    s.snapshotEvery = 0;
    s.checkpointEvery = 1;
    return s;
}

} // namespace

TEST(FastenerLoad, TheFormulaIsZeroAtWholeCyclesAndPeaksAtHalfCycles) {
    const FastenerLoad f = FastenerLoad::sine(70e3, 20);
    EXPECT_NEAR(f(0.0), 0.0, 1e-9);
    EXPECT_NEAR(f(0.05), 0.0, 1e-6);
    EXPECT_NEAR(f(0.025), -140e3, 1e-6);
    EXPECT_NEAR(f(0.0125), -70e3, 1e-6);
}

TEST(FastenerLoad, TheTableInterpolatesAndHoldsItsEnds) {
    const FastenerLoad f = readLoadTable("time [s],force [N]\n0,0\n0.1,-100\n0.3,-50\n", "load.csv");
    EXPECT_DOUBLE_EQ(f(0.05), -50.0);
    EXPECT_DOUBLE_EQ(f(0.2), -75.0);
    EXPECT_DOUBLE_EQ(f(1.0), -50.0);
}

TEST(FastenerLoad, BadTablesAreRefusedNamingTheRow) {
    try {
        readLoadTable("time [s],force [N]\n0,0\n0.2,-1\n0.1,-2\n", "constant/load.csv");
        FAIL() << "a table out of order was accepted";
    } catch (const InputError& e) {
        EXPECT_NE(std::string(e.what()).find("row 4"), std::string::npos) << e.what();
    }
    EXPECT_THROW(readLoadTable("time,force\n0,0\n0.1,x\n", "load.csv"), InputError);
    EXPECT_THROW(readLoadTable("time,force\n0,0\n", "load.csv"), InputError);
    EXPECT_THROW(readLoadTable("time,force\n-1,0\n0.1,0\n", "load.csv"), InputError);
}

TEST(CyclicRun, UnderAHeldLoadTheFloorCarriesWeightPlusLoad) {
    const SlabOnFloor slab = slabOnFloor();
    CyclicRecord record;
    KeepNothing output;
    const double perFastener = 2.0; // four of them: 8 N against a weight of 13 N
    const core::State end = runCyclic(slab.state, slab.record, staticLoad(perFastener), record, output);
    const double weight = end.clumpMass[0] * 9.81;
    ASSERT_EQ(record.cycles.size(), 2u);
    const auto& last = record.samples.back();
    EXPECT_DOUBLE_EQ(last[3], -4 * perFastener);
    EXPECT_NEAR(last[22] / (weight + 4 * perFastener), 1.0, 1e-4);
    EXPECT_EQ(output.snapshots, 2); // cycle 0 and the last
}

TEST(CyclicRun, TheRailsHoldASleeperThatArrivesMovingStillAlongAndAcrossTheTrack) {
    // A relaxation can end with the sleeper still rocking. A held translation keeps the velocity it has,
    // so the rails' hold used to carry this one through the whole run: 0.1 s at 2 cm/s is 2 mm along x.
    SlabOnFloor slab = slabOnFloor();
    slab.state.clumpVelocity[0] = Vec3(0.02, -0.015, 0.0);
    CyclicRecord record;
    KeepNothing output;
    CyclicSettings s = staticLoad(1.0);
    const core::State end = runCyclic(slab.state, slab.record, s, record, output);
    EXPECT_NEAR(end.clumpPosition[0].x(), slab.state.clumpPosition[0].x(), 1e-9);
    EXPECT_NEAR(end.clumpPosition[0].y(), slab.state.clumpPosition[0].y(), 1e-9);
    EXPECT_EQ(end.clumpVelocity[0].x(), 0.0);
    EXPECT_EQ(end.clumpVelocity[0].y(), 0.0);
}

TEST(CyclicRun, AnOffCentreLoadTiltsTheSleeperTowardsIt) {
    SlabOnFloor slab = slabOnFloor();
    CyclicRecord symmetric, oneSided;
    KeepNothing output;
    runCyclic(slab.state, slab.record, staticLoad(3.0), symmetric, output);
    slab.record.fasteners = {Vec3(0.08, -0.01, 0.04), Vec3(0.08, 0.01, 0.04)}; // one rail seat only
    runCyclic(slab.state, slab.record, staticLoad(6.0), oneSided, output);
    // the +x end pressed down turns the slab about +y (right hand rule); the symmetric load does not
    const double tilt = oneSided.samples.back()[6];
    EXPECT_GT(tilt, 0.0);
    EXPECT_GT(tilt, 100 * std::abs(symmetric.samples.back()[6]));
}

TEST(CyclicRun, ResumingFromACheckpointEndsBitIdentical) {
    const SlabOnFloor slab = slabOnFloor();
    CyclicSettings s = staticLoad(2.0);
    s.load = FastenerLoad::sine(2.0, 5.0);
    CyclicRecord straight;
    KeepNothing output;
    const core::State a = runCyclic(slab.state, slab.record, s, straight, output);
    CyclicRecord resumed = output.savedRecord;
    ASSERT_EQ(resumed.cyclesDone, 1);
    KeepNothing again;
    const core::State b = runCyclic(output.saved, slab.record, s, resumed, again);
    EXPECT_EQ(a.position, b.position);
    EXPECT_EQ(a.velocity, b.velocity);
    EXPECT_EQ(straight.samples, resumed.samples);
    EXPECT_EQ(straight.cycles, resumed.cycles);
}

TEST(CyclicRun, OutsideTheBreakageZoneParticlesRunRigidAndComeBackAsTheirClusters) {
    const SlabAndPairs scene = slabAndPairs();
    CyclicSettings s = staticLoad(2.0);
    s.load = FastenerLoad::sine(2.0, 5.0);
    s.breakable = [](const Vec3& centre) { return centre.x() < 0; };
    CyclicRecord record;
    KeepNothing output;
    const core::State end = runCyclic(scene.scene.state, scene.scene.record, s, record, output);

    // while it ran: the pair outside the zone was one rigid body (a clump after the sleeper's), the pair
    // inside two bonded spheres
    const core::State& running = output.saved;
    ASSERT_EQ(running.clumpMass.size(), 2u);
    EXPECT_EQ(running.clump[scene.right], 1);
    EXPECT_EQ(running.clump[scene.right + 1], 1);
    EXPECT_EQ(running.clump[scene.left], -1);
    EXPECT_NEAR(running.clumpMass[1], scene.scene.state.mass[scene.right] + scene.scene.state.mass[scene.right + 1], 1e-15);
    // the written state: both pairs clusters again, with their masses and bonds
    ASSERT_EQ(end.clumpMass.size(), 1u);
    EXPECT_EQ(end.clump[scene.right], -1);
    EXPECT_EQ(end.mass[scene.right], scene.scene.state.mass[scene.right]);
    ASSERT_EQ(end.bonds.size(), 2u);
    for (const core::Bond& b : end.bonds) EXPECT_EQ(b.state, core::BondState::Intact);
    // the rigid form survives a checkpoint's record, and a resumed run ends bit-identical
    std::map<std::string, std::vector<double>> numbers;
    output.savedRecord.store(numbers);
    CyclicRecord resumed = CyclicRecord::load(numbers, "the test's checkpoint");
    EXPECT_EQ(resumed.rigidForm, record.rigidForm);
    KeepNothing again;
    const core::State b = runCyclic(running, scene.scene.record, s, resumed, again);
    EXPECT_EQ(end.position, b.position);
    EXPECT_EQ(end.velocity, b.velocity);
}

TEST(CyclicRun, ABreakageZoneWithoutAParticleIsRefused) {
    const SlabAndPairs scene = slabAndPairs();
    CyclicSettings s = staticLoad(2.0);
    s.breakable = [](const Vec3&) { return false; };
    CyclicRecord record;
    KeepNothing output;
    EXPECT_THROW(runCyclic(scene.scene.state, scene.scene.record, s, record, output), InputError);
}

TEST(Breakage, BreaksThatDoNotThinOutAtTheZoneBoundarySayTheZoneIsTooSmall) {
    // a 1 m cube zone, a band of 0.1 m at every face but the top (beyond it there is no bed)
    const Vec3 lower(0, 0, 0), upper(1, 1, 1);
    const std::array<bool, 6> inBed{true, true, true, true, true, false};
    std::vector<BreakageCounts::Point> uniform, centred;
    for (int i = 0; i < 10; ++i)
        for (int j = 0; j < 10; ++j)
            for (int k = 0; k < 10; ++k) {
                BreakageCounts::Point p;
                p.position = Vec3(0.05 + 0.1 * i, 0.05 + 0.1 * j, 0.05 + 0.1 * k);
                uniform.push_back(p);
                p.position = Vec3(0.5, 0.5, 0.3) + 0.02 * Vec3(i - 4.5, j - 4.5, k - 4.5);
                centred.push_back(p);
            }
    const ZoneEdge even = zoneEdge(uniform, lower, upper, 0.1, inBed);
    EXPECT_EQ(even.inside, 1000);
    // the band holds every point in the outer layer of five faces: 1000 - 8 x 8 x 9
    EXPECT_EQ(even.nearBoundary, 1000 - 8 * 8 * 9);
    EXPECT_NEAR(even.densityRatio(), 1.0, 1e-12);
    EXPECT_TRUE(even.suggestsTooSmall());
    const ZoneEdge inner = zoneEdge(centred, lower, upper, 0.1, inBed);
    EXPECT_EQ(inner.nearBoundary, 0);
    EXPECT_FALSE(inner.suggestsTooSmall());
    // near the open top only: not near a boundary that bounds breakage
    BreakageCounts::Point top;
    top.position = Vec3(0.5, 0.5, 0.99);
    EXPECT_EQ(zoneEdge({top}, lower, upper, 0.1, inBed).nearBoundary, 0);
    // outside the zone: not counted
    top.position = Vec3(0.5, 0.5, 1.5);
    EXPECT_EQ(zoneEdge({top}, lower, upper, 0.1, inBed).inside, 0);
}

/// 1 mm at 10 mm/s in 20 samples, reported at 0.5 mm.
LateralSettings shortPush() {
    LateralSettings s;
    s.rate = 0.01;
    s.finalDisplacement = 0.001;
    s.reportAt = 0.0005;
    s.reportWindow = 0.0002;
    s.samples = 20;
    return s;
}

TEST(LateralPush, TheFaceSplitSumsToThePushForce) {
    const SlabOnFloor slab = slabOnFloor();
    const LateralSettings s = shortPush();
    const LateralResult r = pushLateral(slab.state, slab.record, s);
    ASSERT_EQ(r.samples.size(), 20u);
    const double weight = r.state.clumpMass[0] * 9.81;
    for (const LateralSample& p : r.samples) {
        // the floor is a wall, not ballast: its friction is in the total and in no face's part
        EXPECT_NEAR(p.base + p.crib + p.shoulder + p.top, 0.0, 1e-12);
        EXPECT_DOUBLE_EQ(p.other(), p.total);
    }
    // sliding on the floor: the resistance is the floor friction, mu times the weight
    EXPECT_NEAR(r.atReport.total / (0.5 * weight), 1.0, 1e-3);
    EXPECT_GT(r.samplesInWindow, 0u);
}

/// Keeps the first checkpoint of a push, as the tool's files would after a kill right after it.
struct KeepFirstPushCheckpoint : LateralOutput {
    void checkpoint(int sample, const core::State& state, const LateralRecord& record) override {
        ++count;
        if (count > 1) return;
        firstSample = sample;
        saved = state;
        record.store(numbers);
    }
    int count = 0, firstSample = 0;
    core::State saved;
    std::map<std::string, std::vector<double>> numbers;
};

TEST(LateralPush, ResumingFromACheckpointEndsBitIdentical) {
    const SlabOnFloor slab = slabOnFloor();
    LateralSettings s = shortPush();
    s.checkpointEvery = 7;
    LateralRecord straightRecord;
    KeepFirstPushCheckpoint output;
    const LateralResult straight = pushLateral(slab.state, slab.record, s, straightRecord, &output);
    EXPECT_EQ(output.count, 2); // after samples 7 and 14, none after the last
    ASSERT_EQ(output.firstSample, 7);
    // through the numbers a checkpoint file holds
    LateralRecord resumedRecord = LateralRecord::load(output.numbers, "test");
    ASSERT_EQ(resumedRecord.samples.size(), 7u);
    const LateralResult resumed = pushLateral(slab.state, slab.record, s, resumedRecord, nullptr, &output.saved);
    ASSERT_EQ(resumed.samples.size(), straight.samples.size());
    for (std::size_t k = 0; k < straight.samples.size(); ++k) {
        EXPECT_EQ(resumed.samples[k].displacement, straight.samples[k].displacement) << k;
        EXPECT_EQ(resumed.samples[k].total, straight.samples[k].total) << k;
    }
    EXPECT_EQ(resumed.state.position, straight.state.position);
    EXPECT_EQ(resumed.state.velocity, straight.state.velocity);
    EXPECT_EQ(resumed.steps, straight.steps);
    EXPECT_EQ(resumed.atReport.total, straight.atReport.total);
}

TEST(LateralPush, ADamagedCheckpointRecordIsRefused) {
    std::map<std::string, std::vector<double>> numbers;
    LateralRecord r;
    r.samples.resize(2);
    r.store(numbers);
    numbers["lateralSamples"].pop_back();
    EXPECT_THROW(LateralRecord::load(numbers, "test"), InputError);
    numbers.erase("lateralStart");
    EXPECT_THROW(LateralRecord::load(numbers, "test"), InputError);
}

TEST(Breakage, ZonesFollowTheDocumentedOrder) {
    ZoneLayout z;
    z.sleeperStart = -1.3;
    z.sleeperEnd = 1.3;
    z.baseLevel = 0.35;
    z.railSeatLeft = -0.75;
    z.railSeatRight = 0.75;
    z.voids = {{-0.4, 0.4}};
    EXPECT_EQ(classifyBreak(Vec3(0.0, 0.3, 0.4), z), BreakZone::Crib);
    EXPECT_EQ(classifyBreak(Vec3(1.5, 0.3, 0.4), z), BreakZone::Shoulder);
    EXPECT_EQ(classifyBreak(Vec3(1.5, 0.3, 0.3), z), BreakZone::Shoulder);
    EXPECT_EQ(classifyBreak(Vec3(0.0, 0.3, 0.1), z), BreakZone::Deep);
    EXPECT_EQ(classifyBreak(Vec3(0.1, 0.3, 0.3), z), BreakZone::UnderVoids);
    EXPECT_EQ(classifyBreak(Vec3(-0.8, 0.3, 0.3), z), BreakZone::RailSeatLeft);
    EXPECT_EQ(classifyBreak(Vec3(0.6, 0.3, 0.3), z), BreakZone::RailSeatRight);
    EXPECT_EQ(classifyBreak(Vec3(1.1, 0.3, 0.3), z), BreakZone::UnderSleeper);
}

TEST(Breakage, BreaksAreCountedByCycleModeAndZoneAfterTheStart) {
    ZoneLayout z;
    z.sleeperStart = -1;
    z.sleeperEnd = 1;
    z.baseLevel = 0.3;
    std::vector<core::BondBreak> breaks(4);
    breaks[0].time = 0.5; // before loading: not counted
    breaks[1].time = 1.01;
    breaks[1].mode = core::BondState::BrokenShear;
    breaks[2].time = 1.06;
    breaks[3].time = 1.09;
    breaks[3].mode = core::BondState::BrokenShear;
    breaks[3].position = Vec3(0, 0, 0.35);
    const BreakageCounts c = countBreaks(breaks, 1.0, 20.0, 2, z);
    EXPECT_EQ(c.tension, 1);
    EXPECT_EQ(c.shear, 2);
    ASSERT_EQ(c.perCycle.size(), 2u);
    EXPECT_EQ(c.perCycle[0][1], 1);
    EXPECT_EQ(c.perCycle[1][0], 1);
    EXPECT_EQ(c.perCycle[1][1], 1);
    EXPECT_EQ(c.perZone[static_cast<int>(BreakZone::Crib)][1], 1);
}
