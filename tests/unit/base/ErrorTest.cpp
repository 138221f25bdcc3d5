#include "bdem/base/Error.h"

#include <gtest/gtest.h>

#include <cmath>

using namespace bdem;

TEST(Error, RangeErrorNamesWhereKeyValueAndRange) {
    try {
        requireInRange(1.5, 0.0, 1.0, true, false, "system/runCyclicDict", "localDamping");
        FAIL() << "no error thrown";
    } catch (const InputError& e) {
        const std::string text = e.what();
        EXPECT_NE(text.find("system/runCyclicDict"), std::string::npos) << text;
        EXPECT_NE(text.find("'localDamping'"), std::string::npos) << text;
        EXPECT_NE(text.find("1.5"), std::string::npos) << text;
        EXPECT_NE(text.find("[0, 1)"), std::string::npos) << text;
        EXPECT_EQ(e.key(), "localDamping");
        EXPECT_EQ(e.where(), "system/runCyclicDict");
    }
}

TEST(Error, BoundsAreInclusiveOrExclusiveAsAsked) {
    EXPECT_NO_THROW(requireInRange(0.0, 0.0, 1.0, true, false, "w", "k"));
    EXPECT_THROW(requireInRange(0.0, 0.0, 1.0, false, false, "w", "k"), InputError);
    EXPECT_THROW(requireInRange(1.0, 0.0, 1.0, true, false, "w", "k"), InputError);
    EXPECT_NO_THROW(requireInRange(1.0, 0.0, 1.0, true, true, "w", "k"));
}

TEST(Error, NotANumberIsRejected) {
    EXPECT_THROW(requirePositive(std::nan(""), "w", "k"), InputError);
    EXPECT_THROW(requireNonNegative(std::nan(""), "w", "k"), InputError);
}

TEST(Error, PositiveAndNonNegative) {
    EXPECT_THROW(requirePositive(0.0, "w", "radius"), InputError);
    EXPECT_NO_THROW(requirePositive(1e-300, "w", "radius"));
    EXPECT_THROW(requireNonNegative(-1e-300, "w", "friction"), InputError);
    EXPECT_NO_THROW(requireNonNegative(0.0, "w", "friction"));
}

TEST(Error, InfiniteBoundIsPrintedAsInf) {
    try {
        requirePositive(-2.0, "material 'ballast'", "normalStiffness");
        FAIL();
    } catch (const InputError& e) {
        EXPECT_NE(std::string(e.what()).find("(0, inf)"), std::string::npos) << e.what();
    }
}

TEST(Error, NumbersRoundTrip) {
    EXPECT_EQ(formatNumber(0.1), "0.1");
    EXPECT_EQ(std::stod(formatNumber(1.0 / 3.0)), 1.0 / 3.0);
}
