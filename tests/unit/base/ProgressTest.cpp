// Progress lines: a part of a unit is shown as a part (0.6 of a cycle is not "1/2"), with an ETA.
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
