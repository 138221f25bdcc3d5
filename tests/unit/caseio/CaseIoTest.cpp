// The case directory: state files are lossless and a run continued from one is bit-identical; stages
// are written whole or not at all; CSV tables carry their units.
#include "SceneHelpers.h"
#include "TempDir.h"

#include "bdem/base/Error.h"
#include "bdem/caseio/CaseDirectory.h"
#include "bdem/caseio/StateFile.h"

#include <gtest/gtest.h>

#include <sys/wait.h>
#include <unistd.h>

#include <cstring>
#include <fstream>

using namespace bdem;
using namespace bdem::test;
namespace fs = std::filesystem;

namespace {

template <class T>
bool sameBits(const std::vector<T>& a, const std::vector<T>& b) {
    return a.size() == b.size() && (a.empty() || std::memcmp(a.data(), b.data(), a.size() * sizeof(T)) == 0);
}

void prepare(core::Simulation& sim) {
    buildEveryFeatureScene(sim, 2);
    sim.setAutomaticTimeStep(0.5);
    sim.setWallServo(5, Vec3(0, 0, -1), 0.5, 1e-3, 0.05);
}
} // namespace

TEST(StateFile, WriteThenReadGivesTheSameTables) {
    TempDir dir("bdemCaseIo");
    core::Simulation sim;
    prepare(sim);
    sim.step(3000);
    const core::State a = sim.saveState();
    caseio::StateExtras extras;
    extras.numbers["clusterSize"] = {0.031, 0.045};
    extras.rng = {1, 0xffffffffffffffffull, 42};
    caseio::writeState(dir.root / "s", a, extras);
    caseio::StateExtras back;
    const core::State b = caseio::readState(dir.root / "s", &back);
    EXPECT_TRUE(sameBits(a.position, b.position));
    EXPECT_TRUE(sameBits(a.velocity, b.velocity));
    EXPECT_TRUE(sameBits(a.pairShear, b.pairShear));
    EXPECT_TRUE(sameBits(a.pairJ, b.pairJ));
    EXPECT_TRUE(sameBits(a.wallContactShear, b.wallContactShear));
    EXPECT_TRUE(sameBits(a.accFriction, b.accFriction));
    EXPECT_TRUE(sameBits(a.clumpOrientation, b.clumpOrientation));
    ASSERT_EQ(a.bonds.size(), b.bonds.size());
    ASSERT_EQ(a.breaks.size(), b.breaks.size());
    ASSERT_FALSE(a.breaks.empty());
    EXPECT_EQ(a.breaks.back().time, b.breaks.back().time);
    EXPECT_EQ(a.walls.size(), b.walls.size());
    EXPECT_EQ(a.walls[5].servoTargetForce, b.walls[5].servoTargetForce);
    EXPECT_EQ(a.walls.back().facets.size(), b.walls.back().facets.size());
    EXPECT_EQ(a.time, b.time);
    EXPECT_EQ(a.steps, b.steps);
    EXPECT_EQ(back.numbers.at("clusterSize"), extras.numbers.at("clusterSize"));
    EXPECT_EQ(back.rng, extras.rng);
    EXPECT_EQ(caseio::stateIndexBlocks(dir.root / "s"), 6u) << "state.vtm must open all six files";
}

TEST(StateFile, ContinuingFromTheFileIsBitIdentical) {
    TempDir dir("bdemCaseIo");
    core::Simulation straight, first;
    prepare(straight);
    prepare(first);
    straight.step(6000);
    first.step(3000);
    caseio::writeState(dir.root / "s", first.saveState());
    core::Simulation resumed;
    resumed.loadState(caseio::readState(dir.root / "s"));
    resumed.step(3000);
    EXPECT_TRUE(sameBits(straight.positions(), resumed.positions()));
    EXPECT_TRUE(sameBits(straight.velocities(), resumed.velocities()));
    EXPECT_TRUE(sameBits(straight.angularVelocities(), resumed.angularVelocities()));
    EXPECT_EQ(straight.bondBreaks().size(), resumed.bondBreaks().size());
    EXPECT_EQ(straight.energy().residual(), resumed.energy().residual());
}

TEST(StateFile, MissingOrCorruptFilesAreInputErrors) {
    TempDir dir("bdemCaseIo");
    EXPECT_THROW(caseio::readState(dir.root / "nothing"), InputError);
    core::Simulation sim;
    prepare(sim);
    sim.step(10);
    caseio::writeState(dir.root / "s", sim.saveState());
    fs::resize_file(dir.root / "s" / "contacts.vtp", fs::file_size(dir.root / "s" / "contacts.vtp") / 2);
    EXPECT_THROW(
        {
            core::Simulation other;
            other.loadState(caseio::readState(dir.root / "s"));
        },
        InputError);
}

TEST(Stage, RefusesToOverwriteAndLeavesTheStageAlone) {
    TempDir dir("bdemCaseIo");
    caseio::CaseDirectory c(dir.root);
    {
        caseio::StageWriter w(c, "tool", false);
        std::ofstream(w.folder() / "data") << "first";
        caseio::StageInfo info;
        info.set("tool", "tool");
        w.commit(info);
    }
    EXPECT_TRUE(c.hasStage("tool"));
    EXPECT_THROW(caseio::StageWriter(c, "tool", false), OverwriteRefused);
    std::ifstream in(c.stage("tool") / "data");
    std::string text;
    in >> text;
    EXPECT_EQ(text, "first");
    {
        caseio::StageWriter w(c, "tool", true);
        std::ofstream(w.folder() / "data") << "second";
        w.commit(caseio::StageInfo{});
    }
    std::ifstream again(c.stage("tool") / "data");
    again >> text;
    EXPECT_EQ(text, "second");
}

TEST(Stage, AFailedRunLeavesNoStage) {
    TempDir dir("bdemCaseIo");
    caseio::CaseDirectory c(dir.root);
    try {
        caseio::StageWriter w(c, "tool", false);
        std::ofstream(w.folder() / "data") << "partial";
        throw std::runtime_error("the run failed");
    } catch (const std::runtime_error&) {
    }
    EXPECT_FALSE(fs::exists(c.stage("tool")));
    for (const auto& entry : fs::directory_iterator(dir.root / "stages"))
        ADD_FAILURE() << "left behind: " << entry.path();
    EXPECT_THROW(c.requireStage("tool", "reader"), InputError);
}

TEST(Csv, HeaderNamesQuantitiesAndUnits) {
    TempDir dir("bdemCaseIo");
    caseio::CsvTable t({{"time", "s"}, {"load", "N"}});
    t.addRow({0.0, 1.5});
    t.addRow({0.1, -2.0});
    t.write(dir.root / "a.csv");
    std::ifstream in(dir.root / "a.csv");
    std::string header, row;
    std::getline(in, header);
    std::getline(in, row);
    EXPECT_EQ(header, "time [s],load [N]");
    EXPECT_EQ(row, "0,1.5");
    EXPECT_THROW(t.addRow({1.0}), Error);
}

namespace {
/// The pid of a process that has ended (a child reaped at once).
long deadPid() {
    const pid_t child = ::fork();
    if (child == 0) ::_exit(0);
    int status = 0;
    ::waitpid(child, &status, 0);
    return child;
}

fs::path committedStage(const caseio::CaseDirectory& c, const std::string& name, const std::string& text) {
    caseio::StageWriter stage(c, name, true);
    caseio::writeFileAtomically(stage.folder() / "data.txt", text);
    stage.commit(caseio::StageInfo{});
    return c.stage(name);
}
} // namespace

TEST(CaseLock, ASecondWriterIsRefusedNamingTheHolder) {
    TempDir dir("bdemCaseIo");
    const caseio::CaseDirectory c(dir.root);
    {
        caseio::CaseLock first(c, "runCyclic");
        try {
            caseio::CaseLock second(c, "pushLateral");
            FAIL() << "two writers held the case";
        } catch (const InputError& e) {
            EXPECT_NE(std::string(e.what()).find("runCyclic (pid " + std::to_string(::getpid())), std::string::npos) << e.what();
        }
    }
    EXPECT_NO_THROW(caseio::CaseLock again(c, "pushLateral")) << "the lock goes with its holder";
}

TEST(CaseLock, ALockLeftByAProcessThatIsGoneIsTakenOver) {
    TempDir dir("bdemCaseIo");
    const caseio::CaseDirectory c(dir.root);
    fs::create_directories(dir.root / "stages");
    char host[256] = {};
    ::gethostname(host, sizeof host - 1);
    caseio::writeFileAtomically(dir.root / "stages" / ".lock", std::to_string(deadPid()) + " " + host + " runCyclic\n");
    caseio::CaseLock lock(c, "runCyclic");
    EXPECT_NE(lock.note().find("took over"), std::string::npos);
}

TEST(CaseLock, ALockLeftByAZombieIsTakenOver) {
    // a writer that has ended but whose exit status nobody has collected yet (killed with its parent)
    const pid_t child = ::fork();
    ASSERT_GE(child, 0);
    if (child == 0) ::_exit(0);
    // the child is a zombie once it has exited; /proc shows the state
    for (int k = 0; k < 200; ++k) {
        std::ifstream stat("/proc/" + std::to_string(child) + "/stat");
        std::string line;
        std::getline(stat, line);
        if (line.find(") Z") != std::string::npos) break;
        ::usleep(10000);
    }
    TempDir dir("bdemCaseIo");
    const caseio::CaseDirectory c(dir.root);
    fs::create_directories(dir.root / "stages");
    char host[256] = {};
    ::gethostname(host, sizeof host - 1);
    caseio::writeFileAtomically(dir.root / "stages" / ".lock", std::to_string(child) + " " + host + " runCyclic\n");
    std::string note;
    EXPECT_NO_THROW(note = caseio::CaseLock(c, "runCyclic").note());
    EXPECT_NE(note.find("took over"), std::string::npos);
    ::waitpid(child, nullptr, 0);
    // and a live process's lock still holds: this one's
    caseio::writeFileAtomically(dir.root / "stages" / ".lock", std::to_string(::getpid()) + " " + host + " runCyclic\n");
    EXPECT_THROW(caseio::CaseLock(c, "pushLateral"), InputError);
}

// StageWriter::commit sets the old stage aside, renames the new one in, then removes the old one; a kill
// at either point must leave a case that the next tool completes.
TEST(StageWriter, ACommitKilledBetweenItsRenamesIsCompletedByTheNextTool) {
    TempDir dir("bdemCaseIo");
    const caseio::CaseDirectory c(dir.root);
    const fs::path stage = committedStage(c, "runCyclic", "old\n");
    const std::string pid = std::to_string(deadPid());
    // a whole new stage under the partial name: one committed elsewhere and moved there
    const fs::path partial = dir.root / "stages" / (".runCyclic.partial-" + pid);
    fs::rename(committedStage(c, "scratch", "new\n"), partial);
    fs::rename(stage, dir.root / "stages" / (".runCyclic.old-" + pid)); // the first rename was done
    const auto done = caseio::recoverInterruptedCommits(c);
    ASSERT_EQ(done.size(), 1u);
    EXPECT_NE(done[0].find("completed"), std::string::npos) << done[0];
    std::ifstream in(stage / "data.txt");
    std::string text;
    std::getline(in, text);
    EXPECT_EQ(text, "new");
    EXPECT_FALSE(fs::exists(dir.root / "stages" / (".runCyclic.old-" + pid)));
}

TEST(StageWriter, ACommitKilledBeforeItsNewStageWasWholeIsRolledBack) {
    TempDir dir("bdemCaseIo");
    const caseio::CaseDirectory c(dir.root);
    const fs::path stage = committedStage(c, "pushLateral", "old\n");
    const std::string pid = std::to_string(deadPid());
    fs::rename(stage, dir.root / "stages" / (".pushLateral.old-" + pid));
    fs::create_directories(dir.root / "stages" / (".pushLateral.partial-" + pid)); // no stageInfo: not whole
    const auto done = caseio::recoverInterruptedCommits(c);
    ASSERT_EQ(done.size(), 1u);
    EXPECT_NE(done[0].find("rolled back"), std::string::npos) << done[0];
    EXPECT_NO_THROW(caseio::verifyStage(stage));
}

namespace {
std::string firstLine(const fs::path& file) {
    std::ifstream in(file);
    std::string text;
    std::getline(in, text);
    return text;
}

void commitWithReport(const caseio::CaseDirectory& c, const std::string& name, const std::string& value) {
    caseio::StageWriter stage(c, name, true);
    caseio::writeFileAtomically(stage.folder() / "data.txt", value + "\n");
    caseio::writeFileAtomically(stage.reports() / "summary.csv", value + "\n");
    stage.commit(caseio::StageInfo{});
}
} // namespace

// A run's tables belong to its commit: a run that ends without committing leaves the last commit's
// results in postProcessing, and those carry the id of the stage they came from.
TEST(StageWriter, ReportsReachPostProcessingOnlyThroughTheCommitAndNameIt) {
    TempDir dir("bdemCaseIo");
    const caseio::CaseDirectory c(dir.root);
    commitWithReport(c, "runCyclic", "first");
    const fs::path published = c.postProcessing("runCyclic");
    EXPECT_EQ(firstLine(published / "summary.csv"), "first");
    EXPECT_FALSE(caseio::stageCommitId(c.stage("runCyclic")).empty());
    EXPECT_EQ(caseio::publishedCommitId(published), caseio::stageCommitId(c.stage("runCyclic")));
    EXPECT_NO_THROW(caseio::verifyStage(c.stage("runCyclic"))) << "the reports are part of the stage's checksums";
    {
        caseio::StageWriter unfinished(c, "runCyclic", true);
        caseio::writeFileAtomically(unfinished.reports() / "summary.csv", "unfinished\n");
    } // destroyed without commit, as when the run fails
    EXPECT_EQ(firstLine(published / "summary.csv"), "first");
    commitWithReport(c, "runCyclic", "second");
    EXPECT_EQ(firstLine(published / "summary.csv"), "second");
    EXPECT_EQ(caseio::publishedCommitId(published), caseio::stageCommitId(c.stage("runCyclic")));
}

TEST(StageWriter, ReportsOfACommitKilledBeforeItsPublishAreCopiedAgainByTheNextTool) {
    TempDir dir("bdemCaseIo");
    const caseio::CaseDirectory c(dir.root);
    commitWithReport(c, "pushLateral", "old");
    const fs::path published = c.postProcessing("pushLateral");
    const fs::path saved = dir.root / "savedReports";
    fs::copy(published, saved, fs::copy_options::recursive);
    commitWithReport(c, "pushLateral", "new");
    // as if killed after the stage's renames: the old results are in place, and a half-made copy beside
    fs::remove_all(published);
    fs::rename(saved, published);
    const std::string pid = std::to_string(deadPid());
    fs::create_directories(dir.root / "postProcessing" / (".pushLateral.partial-" + pid));
    ASSERT_NE(caseio::publishedCommitId(published), caseio::stageCommitId(c.stage("pushLateral")));
    const auto done = caseio::recoverInterruptedCommits(c);
    ASSERT_EQ(done.size(), 1u);
    EXPECT_NE(done[0].find("postProcessing/pushLateral: copied again"), std::string::npos) << done[0];
    EXPECT_EQ(firstLine(published / "summary.csv"), "new");
    EXPECT_EQ(caseio::publishedCommitId(published), caseio::stageCommitId(c.stage("pushLateral")));
    EXPECT_FALSE(fs::exists(dir.root / "postProcessing" / (".pushLateral.partial-" + pid)));
    EXPECT_TRUE(caseio::recoverInterruptedCommits(c).empty()) << "a case in order needs nothing done";
}
