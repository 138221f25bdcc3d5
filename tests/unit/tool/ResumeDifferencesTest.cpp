// What a resume may differ in from the run it continues: nothing but raised time limits.
#include "bdem/tool/Tool.h"

#include <gtest/gtest.h>

using namespace bdem;

namespace {
const std::string kRecorded = "system/placeSleeperDict fill.maxTime = 0.5\n"
                              "system/placeSleeperDict relax.damping = 0.7\n"
                              "system/placeSleeperDict relax.maxTime = 2\n"
                              "input stage packBed = 8f885707de9bae77\n";

std::string with(const std::string& line, const std::string& replacement) {
    std::string text = kRecorded;
    text.replace(text.find(line), line.size(), replacement);
    return text;
}
} // namespace

TEST(ResumeDifferences, TheSameIdentityDiffersInNothing) {
    const tool::ResumeDifferences same = tool::resumeDifferences(kRecorded, kRecorded);
    EXPECT_TRUE(same.refused.empty());
    EXPECT_TRUE(same.raisedLimits.empty());
}

TEST(ResumeDifferences, ARaisedTimeLimitIsNamedNotRefused) {
    const tool::ResumeDifferences raised =
        tool::resumeDifferences(kRecorded, with("relax.maxTime = 2", "relax.maxTime = 3.5"));
    EXPECT_TRUE(raised.refused.empty()) << raised.refused;
    EXPECT_EQ(raised.raisedLimits, std::set<std::string>{"relax.maxTime"});
    ASSERT_EQ(raised.raisedSaid.size(), 1u);
    EXPECT_EQ(raised.raisedSaid[0], "system/placeSleeperDict relax.maxTime: 2 at the checkpoint, 3.5 now");
}

TEST(ResumeDifferences, ALoweredLimitOrAnyOtherChangeIsRefused) {
    const tool::ResumeDifferences lowered =
        tool::resumeDifferences(kRecorded, with("fill.maxTime = 0.5", "fill.maxTime = 0.4"));
    EXPECT_NE(lowered.refused.find("fill.maxTime: 0.5 at the checkpoint, 0.4 now"), std::string::npos) << lowered.refused;
    EXPECT_NE(lowered.refused.find("raised on resume, not lowered"), std::string::npos) << lowered.refused;
    EXPECT_NE(tool::resumeDifferences(kRecorded, with("fill.maxTime = 0.5", "fill.maxTime = long")).refused, "");
    // a raised limit does not hide another change beside it
    const std::string both = with("relax.damping = 0.7", "relax.damping = 0.8");
    std::string dampedAndRaised = both;
    dampedAndRaised.replace(dampedAndRaised.find("relax.maxTime = 2"), 17, "relax.maxTime = 3");
    EXPECT_NE(tool::resumeDifferences(kRecorded, dampedAndRaised).refused.find("relax.damping: 0.7 at the checkpoint, 0.8 now"),
              std::string::npos);
    EXPECT_NE(tool::resumeDifferences(kRecorded, with("input stage packBed = 8f885707de9bae77", "input stage packBed = 0")).refused, "");
    EXPECT_NE(tool::resumeDifferences(kRecorded, kRecorded + "system/placeSleeperDict relax.ratio = 0.01\n").refused
                  .find("not recorded at the checkpoint"),
              std::string::npos);
}
