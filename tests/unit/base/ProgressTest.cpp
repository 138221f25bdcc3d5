// Progress lines: a part of a unit is shown as a part (0.6 of a cycle is not "1/2"), with an ETA from the
// last window's pace.
#include "TempDir.h"

#include "bdem/base/Log.h"
#include "bdem/base/Progress.h"

#include <gtest/gtest.h>

#include <fstream>
#include <sstream>

using namespace bdem;

namespace {
/// The log that `write` leaves when its lines go to a file of their own.
template <class Write>
std::string logOf(const char* name, Write write) {
    bdem::test::TempDir dir(name);
    const std::string file = (dir.root / "log").string();
    Log::instance().setQuiet(true);
    Log::instance().openFile(file);
    write();
    std::ifstream in(file);
    std::stringstream text;
    text << in.rdbuf();
    return text.str();
}
/// The last line of `log` whose details are `details`, up to them (empty if there is none).
std::string lastLineWith(const std::string& log, const std::string& details) {
    const std::size_t at = log.rfind(details);
    if (at == std::string::npos) return {};
    const std::size_t start = log.rfind('\n', at);
    return log.substr(start == std::string::npos ? 0 : start + 1, at - (start == std::string::npos ? 0 : start + 1));
}
/// `lines` progress lines at a steady pace: one every `every` seconds, `perLine` units more each.
void steadyPace(Progress& progress, double& now, double& done, int lines, double every, double perLine,
                const std::string& details) {
    for (int line = 0; line < lines; ++line) progress.updateAt(now += every, done += perLine, details);
}
} // namespace

TEST(Progress, APartOfAUnitIsShownAsAPartAndWholeUnitsAsWhole) {
    const std::string log = logOf("bdemProgress", [] {
        Progress progress("cycles", 2, 1e9);
        progress.update(0.6, "t = 0.03 s", true);
        progress.update(1.0, "t = 0.05 s", true);
    });
    EXPECT_NE(log.find("cycles  0.60/2 (30%)"), std::string::npos) << log;
    EXPECT_EQ(log.find("cycles  1/2 (30%)"), std::string::npos) << "0.6 cycles rounded up: " << log;
    EXPECT_NE(log.find("cycles  1/2 (50%)"), std::string::npos) << log;
    EXPECT_NE(log.find("ETA"), std::string::npos) << log;
    EXPECT_NE(log.find("t = 0.03 s"), std::string::npos) << log;
}

TEST(Progress, ABoundReEstimatedAsTheRunGoesIsShownAsABound) {
    const std::string log = logOf("bdemProgressBound", [] {
        Progress progress("rain", 100, 1e9);
        progress.update(50, "t = 0.5 s", true);
        // the step shrank: the same simulated-time cap now needs more steps than first estimated
        progress.setBound(250);
        progress.update(150, "t = 1 s", true);
    });
    EXPECT_NE(log.find("rain  50/100 (50%)"), std::string::npos) << log;
    EXPECT_NE(log.find("rain  150 of at most 250 (60%)"), std::string::npos) << log;
    EXPECT_NE(log.find("ETA at most"), std::string::npos) << log;
    EXPECT_EQ(log.find("(150%)"), std::string::npos) << "the first estimate kept: " << log;
}

TEST(Progress, AResumedRunCountsOnlyItsOwnWorkInItsSpeed) {
    const std::string log = logOf("bdemProgressResumed", [] {
        Progress progress("relax", 1000, 1e9, 900);
        // 900 of the units were done before this run started: a speed from them would be enormous
        progress.update(900, "", true);
    });
    EXPECT_NE(log.find("relax  900/1000 (90%)  0 /s  ETA ?"), std::string::npos) << log;
}

TEST(Progress, TheSpeedIsTheLastWindowsSoARunStoppedForAnHourShowsItsPaceAgain) {
    const std::string log = logOf("bdemProgressWindow", [] {
        Progress progress("relax", 1e6, 5.0);
        ASSERT_DOUBLE_EQ(progress.speedWindow(), 60.0);
        double done = 0;
        double now = 0;
        // 100 steps/s for five minutes, a line every 5 s
        steadyPace(progress, now, done, 60, 5, 500, "before the stop");
        // stopped for an hour: no steps, no lines
        now += 3600;
        progress.updateAt(now += 5, done += 500, "the first line after the stop");
        // then 100 steps/s again for two windows
        steadyPace(progress, now, done, 24, 5, 500, "after the stop");
    });
    // the whole run's average would read about 100 * 725 / 4325 = 16.8 /s at the end
    EXPECT_NE(log.find("  100 /s  ETA 2 h "), std::string::npos) << "before the stop: " << log;
    const std::string firstAfterStop = lastLineWith(log, "the first line after the stop");
    ASSERT_FALSE(firstAfterStop.empty()) << log;
    EXPECT_EQ(firstAfterStop.find(" 100 /s"), std::string::npos) << "the line right after the stop counts the stop: " << log;
    EXPECT_NE(lastLineWith(log, "after the stop").find("  100 /s  ETA 2 h "), std::string::npos)
        << "a window after the stop the speed and ETA are the present pace's again: " << log;
}

TEST(Progress, ASlowerPaceShowsWithinAWindow) {
    const std::string log = logOf("bdemProgressSlower", [] {
        Progress progress("cycles", 100, 10.0);
        ASSERT_DOUBLE_EQ(progress.speedWindow(), 120.0);
        double done = 0;
        double now = 0;
        steadyPace(progress, now, done, 30, 10, 0.2, "fast");
        steadyPace(progress, now, done, 13, 10, 0.05, "slow");
    });
    EXPECT_NE(lastLineWith(log, "slow").find("  0.005 /s"), std::string::npos)
        << "the last line's speed is the slow pace's: " << log;
}
