// The state as declared tables: every declared column round-trips through the engine and the state
// files without a line written for it, a state that breaks its declaration is an input error naming the
// table and column, and damaged state files are refused before anything parses them.
#include "SceneHelpers.h"
#include "TempDir.h"

#include "bdem/base/Error.h"
#include "bdem/caseio/CaseDirectory.h"
#include "bdem/caseio/StateFile.h"
#include "bdem/core/State.h"

#include <gtest/gtest.h>

#include <cstring>
#include <fstream>
#include <random>

using namespace bdem;
using namespace bdem::test;
namespace fs = std::filesystem;

namespace {

core::State everyFeatureState(int steps = 2000, bool mirrored = false) {
    core::Simulation sim;
    const int clump = buildEveryFeatureScene(sim, 1);
    {
        // the spectral limit, so its warm-start columns are filled too
        core::Settings settings = sim.settings();
        settings.stepLimit = core::StepLimit::Spectral;
        sim.setSettings(settings);
    }
    if (mirrored) {
        // a mirror plane just behind the first layer of spheres: they meet their images
        core::Settings settings = sim.settings();
        settings.mirrorPlanes = 1;
        settings.mirrorLower = Vec3(0.0, 0, 0);
        sim.setSettings(settings);
        sim.setClumpMirrorCut(clump, 1);
    }
    sim.setAutomaticTimeStep(0.5);
    sim.setWallServo(5, Vec3(0, 0, -1), 0.5, 1e-3, 0.05);
    sim.step(steps);
    return sim.saveState();
}

/// Every declared column's values as bytes (strings as their text), keyed "table/column".
std::map<std::string, std::string> columnBytes(const core::State& s) {
    std::map<std::string, std::string> out;
    core::forEachColumn(s, [&](const auto& column) {
        std::string bytes;
        for (std::size_t k = 0; k < core::columnSize(column); ++k) {
            const auto& v = core::columnAt(column, k);
            using T = std::decay_t<decltype(v)>;
            if constexpr (std::is_same_v<T, std::string>) bytes += v + '\0';
            else if constexpr (std::is_same_v<T, core::Vec3>) bytes.append(reinterpret_cast<const char*>(v.data()), 3 * sizeof(double));
            else if constexpr (std::is_same_v<T, core::Quat>) bytes.append(reinterpret_cast<const char*>(v.coeffs().data()), 4 * sizeof(double));
            else bytes.append(reinterpret_cast<const char*>(&v), sizeof(T));
        }
        out[std::string(core::tableName(column.info.table)) + "/" + column.info.name] = bytes;
    });
    return out;
}

void expectSameColumns(const core::State& a, const core::State& b) {
    const auto x = columnBytes(a), y = columnBytes(b);
    ASSERT_EQ(x.size(), y.size());
    for (const auto& [name, bytes] : x) EXPECT_TRUE(bytes == y.at(name)) << "column " << name << " differs";
}

/// Replace every free-valued number (not an index, count or flag) by a distinct random one, so a column
/// that a reader or writer forgot could not come back equal by chance.
void scramble(core::State& s, std::uint64_t seed) {
    std::mt19937_64 rng(seed);
    std::uniform_real_distribution<double> positive(0.5, 2.0);
    core::forEachColumn(s, [&](auto column) {
        const core::Check check = column.info.check;
        if (check != core::Check::Finite && check != core::Check::Positive && check != core::Check::NonNegative) return;
        using T = std::decay_t<decltype(core::columnAt(column, 0))>;
        if constexpr (std::is_same_v<T, double> || std::is_same_v<T, core::Vec3>) {
            std::vector<T> values(core::columnSize(column));
            for (T& v : values) {
                if constexpr (std::is_same_v<T, double>) v = positive(rng);
                else v = core::Vec3(positive(rng), positive(rng), positive(rng));
            }
            core::assignColumn(column, std::move(values));
        }
    });
}

std::string readBytes(const fs::path& file) {
    std::ifstream in(file, std::ios::binary);
    return std::string((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
}
void writeBytes(const fs::path& file, const std::string& bytes) {
    std::ofstream out(file, std::ios::binary | std::ios::trunc);
    out << bytes;
}
} // namespace

TEST(StateTables, EveryDeclaredColumnRoundTripsThroughTheStateFiles) {
    TempDir dir("bdemTables");
    core::State a = everyFeatureState();
    scramble(a, 7);
    ASSERT_FALSE(a.pairJ.empty());
    ASSERT_FALSE(a.accFriction.empty());
    ASSERT_FALSE(a.breaks.empty());
    caseio::writeState(dir.root / "s", a);
    const core::State b = caseio::readState(dir.root / "s");
    expectSameColumns(a, b);
}

TEST(StateTables, TheMirrorTablesRoundTripThroughTheStateFilesAndTheEngine) {
    TempDir dir("bdemMirrorTables");
    const core::State a = everyFeatureState(2000, true);
    ASSERT_FALSE(a.mirrorI.empty());
    core::State scrambled = a;
    scramble(scrambled, 8);
    caseio::writeState(dir.root / "s", scrambled);
    expectSameColumns(scrambled, caseio::readState(dir.root / "s"));
    core::Simulation sim;
    sim.loadState(a);
    expectSameColumns(a, sim.saveState());
    // a mirror pair out of order, or through a plane the run does not have, is refused by name
    core::State unordered = a;
    std::swap(unordered.mirrorI.front(), unordered.mirrorJ.front());
    if (unordered.mirrorI.front() != unordered.mirrorJ.front()) {
        EXPECT_THROW(core::validateState(unordered), InputError);
    }
    core::State foreign = a;
    foreign.mirrorImage.front() = 2;
    try {
        core::validateState(foreign);
        ADD_FAILURE() << "a mirror pair through a plane the run does not have was accepted";
    } catch (const InputError& e) {
        EXPECT_NE(std::string(e.what()).find("mirror pairs"), std::string::npos) << e.what();
    }
}

TEST(StateTables, EveryDeclaredColumnRoundTripsThroughTheEngine) {
    const core::State a = everyFeatureState();
    core::Simulation sim;
    sim.loadState(a);
    expectSameColumns(a, sim.saveState());
}

TEST(StateTables, ShrinkingToFitLeavesNoSpareCapacityAndChangesNoValue) {
    core::State a = everyFeatureState(200);
    // grow every table row by row, as a scene is built, so that each column has room to spare
    for (int k = 0; k < 100; ++k) core::appendRow(a, core::Table::Spheres);
    std::size_t spare = 0;
    const auto spareCapacity = [](const auto& column) -> std::size_t {
        if constexpr (requires { column.values.capacity(); }) return column.values.capacity() - column.values.size();
        else if constexpr (requires { column.rows.capacity(); }) return column.rows.capacity() - column.rows.size();
        else return 0;
    };
    core::forEachColumn(a, [&](const auto& column) { spare += spareCapacity(column); });
    ASSERT_GT(spare, 0u) << "the test's state has no spare capacity to give back";
    const core::State before = a;
    core::shrinkToFit(a);
    core::forEachColumn(a, [&](const auto& column) {
        EXPECT_EQ(spareCapacity(column), 0u) << core::tableName(column.info.table) << "/" << column.info.name;
    });
    expectSameColumns(before, a);
}

TEST(StateTables, KeepingEverySphereChangesNothingAndDroppingShortensEverySphereColumn) {
    const core::State a = everyFeatureState();
    core::State same = a;
    same.rebaselineEnergy = true; // what left would take its energy with it; here nothing left
    expectSameColumns(same, core::keepSpheres(a, std::vector<bool>(a.radius.size(), true)));
    std::vector<bool> keep(a.radius.size(), true);
    std::size_t dropped = 0;
    for (std::size_t k = 0; k < keep.size(); ++k)
        if (a.clump[k] < 0 && k % 3 == 0) {
            keep[k] = false;
            ++dropped;
        }
    ASSERT_GT(dropped, 0u);
    const core::State b = core::keepSpheres(a, keep);
    EXPECT_NO_THROW(core::validateState(b));
    core::forEachColumn(b, [&](const auto& column) {
        if (column.info.table != core::Table::Spheres) return;
        EXPECT_EQ(core::columnSize(column), a.radius.size() - dropped) << column.info.name;
    });
}

TEST(StateTables, AColumnOfTheWrongLengthIsAnInputErrorNamingIt) {
    core::State a = everyFeatureState();
    a.previousVelocity.pop_back();
    core::Simulation sim;
    try {
        sim.loadState(a);
        FAIL() << "a ledger column one row short was accepted";
    } catch (const InputError& e) {
        EXPECT_NE(std::string(e.what()).find("previousVelocity"), std::string::npos) << e.what();
        EXPECT_NE(std::string(e.what()).find("spheres"), std::string::npos) << e.what();
    }
}

TEST(StateTables, IndicesAndEnumsOutsideTheirRangeAreInputErrors) {
    const core::State good = everyFeatureState(20000);
    ASSERT_FALSE(good.pairJ.empty());
    ASSERT_FALSE(good.bonds.empty());
    ASSERT_FALSE(good.wallContactFacet.empty());
    const auto refused = [](core::State s, const std::string& column) {
        try {
            core::validateState(s, "test state");
        } catch (const InputError& e) {
            return std::string(e.what()).find(column) != std::string::npos;
        }
        return false;
    };
    {
        core::State s = good;
        s.pairJ[0] = static_cast<std::int32_t>(s.radius.size()) + 5;
        EXPECT_TRUE(refused(s, "'j'"));
    }
    {
        core::State s = good;
        s.bonds[0].state = static_cast<core::BondState>(7);
        EXPECT_TRUE(refused(s, "'state'"));
    }
    {
        core::State s = good;
        s.material[0] = 99;
        EXPECT_TRUE(refused(s, "'material'"));
    }
    {
        core::State s = good;
        s.radius[1] = std::nan("");
        EXPECT_TRUE(refused(s, "'radius'"));
    }
    {
        core::State s = good;
        s.wallContactFacet[0] = 1000;
        EXPECT_TRUE(refused(s, "wallContactFacet"));
    }
}

// placeSleeper added the sleeper (a clump) to a stepped bed: the ledger's per-sphere columns stayed at
// the old sphere count, and keepSpheres then read past their end.
TEST(StateTables, AClumpAddedAfterSteppingKeepsTheLedgerColumnsInStep) {
    core::Simulation sim;
    buildEveryFeatureScene(sim, 1);
    sim.setAutomaticTimeStep(0.5);
    sim.step(100);
    sim.addClump({Vec3(0, 0, 0.5), Vec3(0.02, 0, 0.5)}, {0.01, 0.01}, 0);
    const core::State s = sim.saveState();
    EXPECT_NO_THROW(core::validateState(s));
    EXPECT_NO_THROW(core::keepSpheres(s, std::vector<bool>(s.radius.size(), true)));
}

// A density-scaled phase saved a prepared state with the ledger off; the next phase switched it on and
// the force kernel wrote through empty accumulators.
TEST(StateTables, APreparedStateWithoutLedgerStepsWithTheLedgerOn) {
    core::Simulation off;
    buildEveryFeatureScene(off, 1);
    core::Settings settings = off.settings();
    settings.trackEnergy = false;
    off.setSettings(settings);
    off.setAutomaticTimeStep(0.5);
    off.step(200);
    core::State s = off.saveState();
    ASSERT_TRUE(s.prepared);
    ASSERT_TRUE(s.accFriction.empty());
    s.settings.trackEnergy = true;
    core::Simulation on;
    on.loadState(s);
    on.step(200);
    const core::State after = on.saveState();
    EXPECT_EQ(after.accFriction.size(), after.radius.size());
    EXPECT_TRUE(std::isfinite(on.energy().residual()));
}

TEST(StateTables, DamagedStateFilesAreInputErrorsNamingTheFile) {
    TempDir dir("bdemTables");
    const core::State a = everyFeatureState(500);
    caseio::writeState(dir.root / "good", a);
    std::mt19937_64 rng(11);
    int tried = 0;
    for (const char* name : {"spheres.vtp", "clumps.vtp", "bonds.vtp", "breaks.vtp", "contacts.vtp", "walls.vtp", "state.sums"}) {
        const std::string original = readBytes(dir.root / "good" / name);
        ASSERT_GT(original.size(), 64u);
        std::vector<std::string> damaged;
        damaged.push_back(original.substr(0, original.size() / 2));             // cut short
        damaged.push_back(std::string());                                      // emptied
        for (int k = 0; k < 6; ++k) {                                          // one byte flipped
            std::string bytes = original;
            const std::size_t at = k < 3 ? rng() % std::min<std::size_t>(bytes.size(), 400) : rng() % bytes.size();
            bytes[at] = static_cast<char>(bytes[at] ^ 0x5a);
            damaged.push_back(bytes);
        }
        {                                                                      // a block zeroed
            std::string bytes = original;
            std::fill(bytes.begin() + static_cast<long>(bytes.size() / 2),
                      bytes.begin() + static_cast<long>(std::min(bytes.size(), bytes.size() / 2 + 64)), '\0');
            damaged.push_back(bytes);
        }
        for (const std::string& bytes : damaged) {
            fs::remove_all(dir.root / "bad");
            fs::copy(dir.root / "good", dir.root / "bad");
            writeBytes(dir.root / "bad" / name, bytes);
            ++tried;
            try {
                caseio::readState(dir.root / "bad");
                ADD_FAILURE() << "a damaged " << name << " was accepted";
            } catch (const InputError& e) {
                EXPECT_NE(std::string(e.what()).find(name), std::string::npos) << e.what();
            }
        }
    }
    EXPECT_EQ(tried, 63);
}

TEST(StateTables, AStateWithoutItsManifestIsRefusedNamingTheFormat) {
    TempDir dir("bdemTables");
    caseio::writeState(dir.root / "s", everyFeatureState(10));
    fs::remove(dir.root / "s" / "state.sums");
    try {
        caseio::readState(dir.root / "s");
        FAIL() << "accepted";
    } catch (const InputError& e) {
        EXPECT_NE(std::string(e.what()).find("format"), std::string::npos) << e.what();
    }
}

TEST(StateTables, ACommittedStageIsCheckedFileByFileAgainstItsStageInfo) {
    TempDir dir("bdemTables");
    const caseio::CaseDirectory c(dir.root);
    {
        caseio::StageWriter stage(c, "packBed", false);
        caseio::writeState(stage.folder(), everyFeatureState(10));
        caseio::writeFileAtomically(stage.folder() / "notes.txt", "a file beside the state\n");
        caseio::StageInfo info;
        info.set("tool", "test");
        stage.commit(info);
    }
    const fs::path folder = c.stage("packBed");
    EXPECT_NO_THROW(caseio::readState(folder));
    const auto refusedNaming = [&](const std::string& name) {
        try {
            caseio::readState(folder);
        } catch (const InputError& e) {
            return std::string(e.what()).find(name) != std::string::npos;
        }
        return false;
    };
    const std::string notes = readBytes(folder / "notes.txt"), info = readBytes(folder / "stageInfo");
    writeBytes(folder / "notes.txt", "a file beside the statE\n");
    EXPECT_TRUE(refusedNaming("notes.txt"));
    writeBytes(folder / "notes.txt", notes);
    std::string edited = info;
    edited[edited.find("tool = test") + 7] = 'b';
    writeBytes(folder / "stageInfo", edited);
    EXPECT_TRUE(refusedNaming("stageInfo"));
    writeBytes(folder / "stageInfo", info + "branchedFrom = /somewhere/stages/packBed\n");
    EXPECT_NO_THROW(caseio::readState(folder)) << "etc/RunFunctions' branchCase appends this line";
    writeBytes(folder / "stageInfo", info);
    writeBytes(folder / "extra.vtp", "x");
    EXPECT_TRUE(refusedNaming("extra.vtp"));
}
