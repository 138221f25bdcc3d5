// Dictionaries: defaults, file values, overrides, and the errors a user sees for each kind of mistake.
#include "bdem/base/Error.h"
#include "bdem/config/Dictionary.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

using namespace bdem;
using namespace bdem::config;
namespace fs = std::filesystem;

namespace {
Schema exampleSchema() {
    Schema s("system/exampleDict", "an example");
    s.real("rain.dropHeight", 0.2, positive(), "height of the lowest particle above the bed top [m]")
        .integer("rain.particles", 100, atLeast(1), "number of particles [-]")
        .flag("compaction.enabled", true, "compact with a plate")
        .choice("compaction.control", "force", {"force", "displacement"}, "how the plate is driven")
        .text("output.name", "bed", "file stem");
    return s;
}

struct TempCase {
    fs::path root;
    TempCase() {
        root = fs::temp_directory_path() / ("bdemDict" + std::to_string(::testing::UnitTest::GetInstance()->random_seed()) +
                                            ::testing::UnitTest::GetInstance()->current_test_info()->name());
        fs::remove_all(root);
        fs::create_directories(root / "system");
    }
    ~TempCase() { fs::remove_all(root); }
    void write(const std::string& text) const { std::ofstream(root / "system/exampleDict") << text; }
};

std::string messageOf(const std::function<void()>& f) {
    try {
        f();
    } catch (const InputError& e) {
        return e.what();
    }
    return "(no error)";
}
} // namespace

TEST(Dictionary, DefaultsFileValuesAndOverrides) {
    const Schema schema = exampleSchema();
    TempCase c;
    c.write("# a comment\n[rain]\ndropHeight = 0.5  # metres\n[compaction]\ncontrol = displacement\n");
    const Dictionary d = Dictionary::read(schema, c.root, {"rain.particles=7"});
    EXPECT_DOUBLE_EQ(d.real("rain.dropHeight"), 0.5);
    EXPECT_EQ(d.integer("rain.particles"), 7);
    EXPECT_TRUE(d.flag("compaction.enabled"));
    EXPECT_EQ(d.text("compaction.control"), "displacement");
    EXPECT_EQ(d.origin("rain.dropHeight"), "file");
    EXPECT_EQ(d.origin("rain.particles"), "-set");
    EXPECT_EQ(d.origin("output.name"), "default");
    EXPECT_NE(d.effectiveSettings().find("output.name = bed   # default"), std::string::npos);
    EXPECT_NE(d.fileHash(), "none");
}

TEST(Dictionary, UnknownKeySuggestsTheNearest) {
    const Schema schema = exampleSchema();
    TempCase c;
    c.write("[rain]\ndropHieght = 0.5\n");
    const std::string m = messageOf([&] { Dictionary::read(schema, c.root); });
    EXPECT_NE(m.find("system/exampleDict"), std::string::npos) << m;
    EXPECT_NE(m.find("rain.dropHieght"), std::string::npos) << m;
    EXPECT_NE(m.find("did you mean 'rain.dropHeight'"), std::string::npos) << m;
}

TEST(Dictionary, OutOfRangeAndMalformedValuesNameFileKeyAndRange) {
    const Schema schema = exampleSchema();
    TempCase c;
    c.write("[rain]\ndropHeight = -1\n");
    std::string m = messageOf([&] { Dictionary::read(schema, c.root); });
    EXPECT_NE(m.find("system/exampleDict"), std::string::npos) << m;
    EXPECT_NE(m.find("rain.dropHeight"), std::string::npos) << m;
    EXPECT_NE(m.find("(0, inf)"), std::string::npos) << m;
    c.write("[rain]\ndropHeight = 0.2m\n");
    m = messageOf([&] { Dictionary::read(schema, c.root); });
    EXPECT_NE(m.find("'0.2m'"), std::string::npos) << m;
    c.write("[rain]\nparticles = 2.5\n");
    m = messageOf([&] { Dictionary::read(schema, c.root); });
    EXPECT_NE(m.find("integer"), std::string::npos) << m;
    c.write("[compaction]\ncontrol = servo\n");
    m = messageOf([&] { Dictionary::read(schema, c.root); });
    EXPECT_NE(m.find("force, displacement"), std::string::npos) << m;
    c.write("[compaction]\nenabled = maybe\n");
    m = messageOf([&] { Dictionary::read(schema, c.root); });
    EXPECT_NE(m.find("true or false"), std::string::npos) << m;
    c.write("[rain]\nparticles = 3\nparticles = 4\n");
    m = messageOf([&] { Dictionary::read(schema, c.root); });
    EXPECT_NE(m.find("twice"), std::string::npos) << m;
    c.write("");
    m = messageOf([&] { Dictionary::read(schema, c.root, {"rain.dropHeight=nan"}); });
    EXPECT_NE(m.find("-set rain.dropHeight"), std::string::npos) << m;
}

TEST(Dictionary, MissingFileIsAnErrorUnlessOptional) {
    const Schema schema = exampleSchema();
    TempCase c;
    const std::string m = messageOf([&] { Dictionary::read(schema, c.root); });
    EXPECT_NE(m.find("not found"), std::string::npos) << m;
    EXPECT_NE(m.find("-printDict"), std::string::npos) << m;
    EXPECT_NO_THROW(Dictionary::read(schema, c.root, {}, true));
}

TEST(Dictionary, CommentedDefaultsReadBackAsTheDefaults) {
    const Schema schema = exampleSchema();
    TempCase c;
    const std::string text = schema.commentedDefaults();
    EXPECT_NE(text.find("# height of the lowest particle above the bed top [m]; range (0, inf)"), std::string::npos)
        << text;
    c.write(text);
    const Dictionary d = Dictionary::read(schema, c.root);
    for (const Key& key : schema.keys()) EXPECT_EQ(d.origin(key.name), "file") << key.name;
    EXPECT_DOUBLE_EQ(d.real("rain.dropHeight"), 0.2);
    EXPECT_EQ(d.text("output.name"), "bed");
}

TEST(Dictionary, MalformedOverride) {
    EXPECT_THROW(splitOverride("rain.dropHeight", "-set"), InputError);
    EXPECT_THROW(splitOverride("=3", "-set"), InputError);
    EXPECT_EQ(splitOverride(" a.b = 3 ", "-set").second, "3");
}

namespace {
fs::path writePreset(const TempCase& c, const std::string& text) {
    const fs::path path = c.root / "myPreset";
    std::ofstream(path) << text;
    return path;
}
const std::vector<std::string> presetDictionaries = {"controlDict", "exampleDict", "otherDict"};
} // namespace

TEST(Preset, SitsBetweenTheDefaultsAndTheCaseFile) {
    const Schema schema = exampleSchema();
    TempCase c;
    const Preset preset = Preset::read(writePreset(c, "# a preset\n[exampleDict]\nrain.dropHeight = 0.3\n"
                                                      "rain.particles = 11\n[otherDict]\nx.y = 1\n"),
                                       "mine", presetDictionaries);
    c.write("[rain]\nparticles = 5\n");
    const Dictionary d = Dictionary::read(schema, c.root, {"output.name=over"}, false, &preset);
    EXPECT_DOUBLE_EQ(d.real("rain.dropHeight"), 0.3); // the preset over the default
    EXPECT_EQ(d.origin("rain.dropHeight"), "preset");
    EXPECT_EQ(d.integer("rain.particles"), 5); // the case's file over the preset
    EXPECT_EQ(d.origin("rain.particles"), "file");
    EXPECT_EQ(d.text("output.name"), "over");
    EXPECT_NE(d.effectiveSettings().find("rain.dropHeight = 0.3   # from the preset"), std::string::npos);
    // a changed preset changes the dictionary's hash, as a changed file does (checkpoints compare it)
    const Dictionary without = Dictionary::read(schema, c.root, {}, false);
    EXPECT_NE(d.fileHash(), without.fileHash());
    // -set over the preset
    EXPECT_DOUBLE_EQ(Dictionary::read(schema, c.root, {"rain.dropHeight=0.9"}, false, &preset).real("rain.dropHeight"),
                     0.9);
}

TEST(Preset, ValuesAreCheckedLikeTheFile) {
    const Schema schema = exampleSchema();
    TempCase c;
    c.write("");
    const Preset typo = Preset::read(writePreset(c, "[exampleDict]\nrain.dropHieght = 0.3\n"), "mine", presetDictionaries);
    std::string m = messageOf([&] { Dictionary::read(schema, c.root, {}, false, &typo); });
    EXPECT_NE(m.find("preset 'mine'"), std::string::npos) << m;
    EXPECT_NE(m.find("[exampleDict]"), std::string::npos) << m;
    EXPECT_NE(m.find("did you mean 'rain.dropHeight'"), std::string::npos) << m;
    const Preset negative = Preset::read(writePreset(c, "[exampleDict]\nrain.dropHeight = -1\n"), "mine", presetDictionaries);
    m = messageOf([&] { Dictionary::read(schema, c.root, {}, false, &negative); });
    EXPECT_NE(m.find("rain.dropHeight"), std::string::npos) << m;
    EXPECT_NE(m.find("(0, inf)"), std::string::npos) << m;
}

TEST(Preset, MalformedPresetsAreRefusedWithTheLine) {
    TempCase c;
    std::string m = messageOf([&] { Preset::read(writePreset(c, "[exampelDict]\na.b = 1\n"), "p", presetDictionaries); });
    EXPECT_NE(m.find("line 1"), std::string::npos) << m;
    EXPECT_NE(m.find("did you mean '[exampleDict]'"), std::string::npos) << m;
    m = messageOf([&] { Preset::read(writePreset(c, "a.b = 1\n"), "p", presetDictionaries); });
    EXPECT_NE(m.find("before the first"), std::string::npos) << m;
    m = messageOf([&] { Preset::read(writePreset(c, "[exampleDict]\n\na.b = 1\na.b = 2\n"), "p", presetDictionaries); });
    EXPECT_NE(m.find("line 4"), std::string::npos) << m;
    EXPECT_NE(m.find("twice"), std::string::npos) << m;
    m = messageOf([&] { Preset::read(writePreset(c, "[controlDict]\nrun.seed = 2\nrun.preset = quick\n"), "p", presetDictionaries); });
    EXPECT_NE(m.find("line 3"), std::string::npos) << m;
    EXPECT_NE(m.find("cannot set run.preset"), std::string::npos) << m;
    m = messageOf([&] { Preset::read(c.root / "absent", "absent", presetDictionaries); });
    EXPECT_NE(m.find("no such file"), std::string::npos) << m;
    EXPECT_NE(m.find("myPreset"), std::string::npos) << m; // lists the presets beside it
}
