// The phases that build a bed end at rest by the ratio or, where it is set, by creep: the mass centre of
// the moving bodies sinking slower than a speed over consecutive windows while the ratio is below a cap.
// A phase resumed from a checkpoint in the middle of a creep window ends where the unbroken run does.
#include "PackingSteps.h"
#include "SceneHelpers.h"
#include "TempDir.h"
#include "bdem/base/Error.h"
#include "bdem/base/Log.h"

#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <limits>
#include <optional>
#include <sstream>

using namespace bdem;
using namespace bdem::ballast;

namespace {

constexpr double kRadius = 0.01;

/// Spheres resting on a floor plane under damped gravity; with `faller`, one more sphere 1 m above the
/// others that falls freely for the whole phase (it weighs, touches nothing, and sinks ever faster).
/// massScale: every mass that many times the real one under the real weight (gravity divided by it), as
/// packBed's unload phase runs.
/// fallingClump: the faller is a one-sphere clump (a body such as a sleeper), not a sphere.
core::Simulation restingRow(bool faller, double massScale = 1.0, bool fallingClump = false) {
    core::Simulation sim;
    sim.setSettings(test::settings(Vec3(0, 0, -9.81 / massScale), 0.7));
    const int m = sim.addMaterial(test::material(1e5, 1e5, 0.5, 2600.0 * massScale));
    sim.addPlane("floor", Vec3::Zero(), Vec3::UnitZ(), test::wallMaterial(1e5, 1e5, 0.5));
    for (int k = 0; k < 3; ++k) sim.addSphere(Vec3(4 * kRadius * k, 0, kRadius), kRadius, m);
    if (faller && fallingClump) sim.addClump({Vec3(0.5, 0, 1.0)}, {kRadius}, m, nullptr, -1);
    else if (faller) sim.addSphere(Vec3(0.5, 0, 1.0), kRadius, m);
    sim.setTimeStep(0.2 * sim.criticalTimeStep());
    return sim;
}

PhaseControl creepControl(double speed, double window, double ratioCap) {
    PhaseControl control;
    control.checkInterval = 50;
    control.progressInterval = 1e9;
    control.creepSpeed = speed;
    control.creepWindow = window;
    control.creepRatio = ratioCap;
    return control;
}

// the target 0 is never reached, so only the creep criterion can end these phases
constexpr double kUnreachableRatio = 0.0;

} // namespace

TEST(PhaseCreepCriterion, ABedAtRestEndsByCreepWhereTheRatioCannotEndIt) {
    core::Simulation sim = restingRow(false);
    const PhaseReport report = runPhase(sim, "relax", kUnreachableRatio, 1.0, creepControl(1e-4, 0.01, 0.05), {}, {}, false);
    EXPECT_TRUE(report.converged);
    EXPECT_TRUE(report.atRestByCreep);
    EXPECT_LT(std::abs(report.creepSpeed), 1e-4);
    // two calm windows at least, and well before the time limit
    EXPECT_GE(report.simulatedTime, 0.02);
    EXPECT_LT(report.simulatedTime, 0.5);

    core::Simulation ratioOnly = restingRow(false);
    const PhaseReport without = runPhase(ratioOnly, "relax", kUnreachableRatio, 0.1, creepControl(0.0, 0.01, 0.05), {}, {}, false);
    EXPECT_FALSE(without.converged);
    EXPECT_FALSE(without.atRestByCreep);
    EXPECT_TRUE(std::isnan(without.creepSpeed)) << "no window is measured with the criterion off";
    EXPECT_GE(without.simulatedTime, 0.1);
}

TEST(PhaseCreepCriterion, ASinkingBodyIsNotAtRest) {
    // the faller's unbalanced force is its weight less its local damping, the resting spheres' nearly
    // zero, so the ratio stays below the cap of 1: only the speed keeps the phase going
    core::Simulation sim = restingRow(true);
    const PhaseReport report = runPhase(sim, "relax", kUnreachableRatio, 0.1, creepControl(1e-4, 0.01, 1.0), {}, {}, false);
    EXPECT_FALSE(report.converged);
    // the faller falls at (1 - 0.7) g at least (the local damping takes 0.7 of its weight): after 0.1 s
    // it moves at about 0.3 m/s, the mass centre of four at a quarter of that
    EXPECT_GT(report.creepSpeed, 0.03);
}

// the falling clump of restingRow(true, 1, true) is clump 0
constexpr int kFallingClump = 0;

TEST(PhaseCreepCriterion, ABodyWithItsOwnTestIsLeftOutOfTheCreep) {
    core::Simulation counted = restingRow(true, 1.0, true);
    const PhaseReport withIt = runPhase(counted, "relax", kUnreachableRatio, 0.1, creepControl(1e-4, 0.01, 1.0), {}, {}, false);
    EXPECT_FALSE(withIt.converged) << "the falling clump sinks the mass centre of the four";
    EXPECT_GT(withIt.creepSpeed, 0.03);

    core::Simulation leftOut = restingRow(true, 1.0, true);
    PhaseControl control = creepControl(1e-4, 0.01, 1.0);
    control.creepExceptClump = kFallingClump;
    control.creepExceptName = "faller";
    const PhaseReport without = runPhase(leftOut, "relax", kUnreachableRatio, 0.1, control, {}, {}, false);
    EXPECT_TRUE(without.converged) << "the row alone is at rest";
    EXPECT_TRUE(without.atRestByCreep);
    EXPECT_LT(std::abs(without.creepSpeed), 1e-4);
}

TEST(RelaxBedAtRest, TheWatchedBodyIsJudgedByItsOwnTestNotByTheBedsCreep) {
    const core::State start = restingRow(true, 1.0, true).saveState();
    const PhaseControl control = creepControl(1e-4, 0.01, 1.0);
    auto relax = [&](int clump) {
        PhaseChain chain(StageCheckpoints{}, control);
        // its own test passes at once: only the creep can hold the phase
        const BodyAtRest body{"faller", [](const core::Simulation&) { return 0.0; }, 1.0, clump};
        return relaxBed([&start] { return start; }, false, 0.2, kUnreachableRatio, 0.1, 1.0, false, chain, body);
    };
    EXPECT_FALSE(relax(-1).converged) << "counted in the creep, the faller keeps the bed from rest";
    const RelaxOutcome judgedApart = relax(kFallingClump);
    EXPECT_TRUE(judgedApart.converged);
    ASSERT_FALSE(judgedApart.phases.empty());
    EXPECT_TRUE(judgedApart.phases[0].atRestByCreep);
}

TEST(PhaseCreepCriterion, ABedOfScaledMassesIsJudgedAtTheRealPace) {
    // four times the masses under the same weight: the same motion, twice as slow, with a step twice as
    // long; at that time scale the windows and the speed are those of the real bed
    core::Simulation real = restingRow(true), scaled = restingRow(true, 4.0);
    const PhaseControl control = creepControl(1e-4, 0.01, 1.0);
    PhaseControl scaledControl = control;
    scaledControl.creepTimeScale = 2.0;
    const PhaseReport atReal = runPhase(real, "relax", kUnreachableRatio, 0.1, control, {}, {}, false);
    const PhaseReport atScaled = runPhase(scaled, "relax", kUnreachableRatio, 0.2, scaledControl, {}, {}, false);
    ASSERT_GT(atReal.creepSpeed, 0.03);
    EXPECT_NEAR(scaled.timeStep(), 2.0 * real.timeStep(), 1e-12 * real.timeStep());
    EXPECT_EQ(atScaled.steps, atReal.steps);
    EXPECT_NEAR(atScaled.creepSpeed, atReal.creepSpeed, 1e-6 * atReal.creepSpeed);
}

TEST(PhaseCreepCriterion, TheRatioCapKeepsABedOutOfBalanceFromRest) {
    // any speed passes; the ratio with the faller (its unbalanced weight over four bodies, against the
    // resting spheres' contact forces) decides: a cap below it holds the phase to its time limit
    core::Simulation probe = restingRow(true);
    const double ratio = runPhase(probe, "relax", kUnreachableRatio, 0.05, creepControl(0.0, 0.01, 1.0), {}, {}, false).finalRatio;
    ASSERT_GT(ratio, 0.01);
    for (const double cap : {0.8 * ratio, 1.25 * ratio}) {
        core::Simulation sim = restingRow(true);
        const PhaseReport report = runPhase(sim, "relax", kUnreachableRatio, 0.2, creepControl(1e9, 0.01, cap), {}, {}, false);
        EXPECT_EQ(report.converged, cap > ratio) << "cap " << cap;
        EXPECT_EQ(report.atRestByCreep, cap > ratio) << "cap " << cap;
    }
}

TEST(PhaseCreepCriterion, AResumedPhaseEndsAtTheSameStepAsTheUnbrokenOne) {
    // windows of 0.01 s span several checkpoints (one every check of 50 steps), so checkpoint 5 falls
    // inside a window with its start and height to carry over
    const PhaseControl base = creepControl(1e-4, 0.01, 0.05);
    std::optional<core::State> savedState;
    std::optional<PhaseResume> savedWhere;
    int count = 0;
    PhaseControl unbroken = base;
    unbroken.checkpointEvery = 1;
    unbroken.checkpoint = [&](core::Simulation& running, const PhaseResume& where) {
        const core::State saved = running.saveState();
        if (++count == 5) {
            savedState = saved;
            savedWhere = where;
        }
        running.loadState(saved); // as the chain does, so that both paths reload there
    };
    core::Simulation first = restingRow(false);
    const PhaseReport whole = runPhase(first, "relax", kUnreachableRatio, 1.0, unbroken, {}, {}, false);
    ASSERT_TRUE(whole.atRestByCreep);
    ASSERT_TRUE(savedState && savedWhere);
    ASSERT_GT(savedState->time - savedWhere->creepWindowStart, 0.0) << "checkpoint 5 is not inside a window";

    PhaseControl resumed = base;
    resumed.checkpointEvery = 1;
    resumed.checkpoint = [](core::Simulation& running, const PhaseResume&) { running.loadState(running.saveState()); };
    resumed.resume = &*savedWhere;
    core::Simulation second;
    second.loadState(*savedState);
    const PhaseReport again = runPhase(second, "relax", kUnreachableRatio, 1.0, resumed, {}, {}, false);
    EXPECT_TRUE(again.atRestByCreep);
    EXPECT_EQ(again.steps, whole.steps);
    EXPECT_EQ(again.creepSpeed, whole.creepSpeed);
    EXPECT_EQ(second.positions(), first.positions());
}

// A long relaxation's log says, window by window, whether the creep is on its way to the limit
TEST(PhaseCreepCriterion, TheWindowLogSaysWhenTheFallWouldReachTheLimit) {
    const double nan = std::numeric_limits<double>::quiet_NaN();
    EXPECT_EQ(creepOutlook(nan, 7e-4, 3e-4, 0.05), "") << "no window before to compare with";
    EXPECT_EQ(creepOutlook(8e-4, 2e-4, 3e-4, 0.05), "") << "already below the limit";
    EXPECT_NE(creepOutlook(7.1e-4, 7.2e-4, 3e-4, 0.05).find("not falling"), std::string::npos);
    // 8e-4 falling to 0.8 of itself a window: 3.3e-4 after 4 more, 2.6e-4 after 5
    const std::string falling = creepOutlook(1e-3, 8e-4, 3e-4, 0.05);
    EXPECT_NE(falling.find("to 0.8 of it"), std::string::npos) << falling;
    EXPECT_NE(falling.find("about 5 more windows (0.25 s)"), std::string::npos) << falling;
    // a bed rising back (negative creep) is judged by its size
    EXPECT_NE(creepOutlook(-1e-3, -8e-4, 3e-4, 0.05).find("about 5 more windows"), std::string::npos);
}

// placeSleeper's light sleeper could still rock when the bed's criteria held: relaxBed's `atRest` must
// hold too for either of its phases to end, and a body that never comes to rest fails the relaxation
TEST(RelaxBedAtRest, BothPhasesWaitForTheWatchedBody) {
    const core::State row = restingRow(false).saveState();
    PhaseControl control = creepControl(0.0, 0.01, 0.05);
    auto relax = [&](const BodyAtRest& atRest) {
        PhaseChain chain(StageCheckpoints{}, control);
        return relaxBed([&row] { return row; }, false, 0.2, 0.05, 0.2, 1.0, false, chain, atRest);
    };
    const RelaxOutcome alone = relax({});
    ASSERT_TRUE(alone.converged);
    ASSERT_EQ(alone.phases.size(), 2u);
    const double gate = 0.05;
    ASSERT_LT(alone.phases[0].simulatedTime, 0.5 * gate) << "the bed alone must end before the gate for the test to mean anything";

    // the watched body comes to rest at `gate`: the first phase waits for it, then ends at once
    const RelaxOutcome gated = relax({"body", [&](const core::Simulation& sim) { return gate - sim.time(); }, 0.0});
    EXPECT_TRUE(gated.converged);
    EXPECT_GE(gated.phases[0].simulatedTime, gate);
    EXPECT_LT(gated.phases[0].simulatedTime, gate + 0.2 * gate);

    // a body that never comes to rest holds the first phase to its time limit, and the relaxation ends
    // there: the bonded phase could not make it a success
    const RelaxOutcome never = relax({"body", [](const core::Simulation&) { return 1.0; }, 0.5});
    EXPECT_FALSE(never.converged);
    ASSERT_EQ(never.phases.size(), 1u);
    EXPECT_GE(never.phases[0].simulatedTime, 0.2 - 1e-9);
}

namespace {
/// Keeps the latest checkpoint, as a tool's work folder does.
struct LatestCheckpoint : StageCheckpointSink {
    core::State state;
    CheckpointRecord record;
    int count = 0;
    void checkpoint(int n, const core::State& s, const CheckpointRecord& r) override {
        count = n;
        state = s;
        record = r;
    }
    StageCheckpoints resumingFrom(std::set<std::string> raised) const {
        StageCheckpoints from;
        from.resumeState = &state;
        from.resumeRecord = &record;
        from.resumeSource = "the test's checkpoint";
        from.raisedLimits = std::move(raised);
        return from;
    }
};
} // namespace

// A relaxation that failed at its time limit leaves its last checkpoint inside the phase; resumed with a
// raised limit it goes on there and ends as a run given that limit from the start does
TEST(RelaxBedAtRest, ARaisedLimitGoesOnFromTheFailedRunsLastCheckpoint) {
    const core::State row = restingRow(false).saveState();
    PhaseControl control = creepControl(0.0, 0.01, 0.05);
    control.checkpointEvery = 1;
    const double gate = 0.05; // the watched body comes to rest here
    const BodyAtRest body{"body", [&](const core::Simulation& sim) { return gate - sim.time(); }, 0.0};
    auto relax = [&](const StageCheckpoints& checkpoints, double maxTime) {
        PhaseChain chain(checkpoints, control);
        return relaxBed([&row] { return row; }, false, 0.2, 0.05, maxTime, 1.0, false, chain, body);
    };
    const RelaxOutcome whole = relax(StageCheckpoints{}, 0.2);
    ASSERT_TRUE(whole.converged);

    LatestCheckpoint latest;
    StageCheckpoints first;
    first.sink = &latest;
    const RelaxOutcome failed = relax(first, 0.5 * gate);
    ASSERT_FALSE(failed.converged);
    ASSERT_GT(latest.count, 0);
    ASSERT_FALSE(latest.record.at("chain.within").empty()) << "the failed phase's last checkpoint must lie within it";

    const LatestCheckpoint kept = latest;
    const RelaxOutcome resumed = relax(kept.resumingFrom({"relax.maxTime"}), 0.2);
    ASSERT_TRUE(resumed.converged);
    ASSERT_EQ(resumed.phases.size(), whole.phases.size());
    for (std::size_t k = 0; k < whole.phases.size(); ++k) EXPECT_EQ(resumed.phases[k].steps, whole.phases[k].steps) << k;
    EXPECT_EQ(resumed.state.position, whole.state.position);
}

// A phase that ended at its time limit before the checkpoint (a fill goes on after it) would have gone on
// under a raised limit: it is not skipped then, whatever other limit is raised
TEST(PhaseChainResume, APhaseDoneAtItsLimitRefusesThatLimitRaised) {
    LatestCheckpoint latest;
    StageCheckpoints first;
    first.sink = &latest;
    {
        PhaseChain chain(first, creepControl(0.0, 0.01, 0.05));
        ASSERT_EQ(chain.begin("fill", "fill.maxTime"), PhaseChain::Start::Fresh);
        core::Simulation sim = restingRow(true);
        ASSERT_FALSE(chain.run(sim, kUnreachableRatio, 0.01).converged);
        chain.end(sim.saveState());
    }
    const LatestCheckpoint kept = latest;
    EXPECT_THROW(PhaseChain(kept.resumingFrom({"fill.maxTime"}), PhaseControl{}).begin("fill", "fill.maxTime"), InputError);
    EXPECT_EQ(PhaseChain(kept.resumingFrom({"relax.maxTime"}), PhaseControl{}).begin("fill", "fill.maxTime"),
              PhaseChain::Start::Done);
    EXPECT_EQ(PhaseChain(kept.resumingFrom({}), PhaseControl{}).begin("fill", "fill.maxTime"), PhaseChain::Start::Done);
}

// a phase that has met the bed's criteria and waits on another condition says so in its progress lines
TEST(RelaxBedAtRest, TheProgressLinesSayWhatThePhaseWaitsFor) {
    core::Simulation sim = restingRow(false);
    const PhaseCondition waiting{[&sim] { return sim.time() >= 0.02; }, [] { return std::string("sleeper 0.042 m/s"); }};
    bdem::test::TempDir dir("bdemPhaseWaits");
    const std::string file = (dir.root / "log").string();
    Log::instance().setQuiet(true);
    Log::instance().openFile(file);
    const PhaseReport report = runPhase(sim, "relax", 0.05, 0.2, creepControl(0.0, 0.01, 0.05), {}, waiting, false);
    std::ifstream in(file);
    std::stringstream text;
    text << in.rdbuf();
    const std::string printed = text.str();
    EXPECT_TRUE(report.converged);
    EXPECT_NE(printed.find("ratio = "), std::string::npos) << printed;
    EXPECT_NE(printed.find("sleeper 0.042 m/s"), std::string::npos) << printed;
}
