#include "bdem/core/Material.h"

#include "bdem/base/Error.h"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

using namespace bdem::core;

TEST(Material, SeriesCombinationOfPaperTableOne) {
    // Table 1 of the reference paper: ballast balls 1e8 N/m each -> a ballast-ballast contact of 5e7 N/m.
    Material ballast;
    ballast.normalStiffness = ballast.shearStiffness = 1e8;
    const ContactLaw law = combine(ballast, ballast, StiffnessConvention::PerBallSeries);
    EXPECT_DOUBLE_EQ(law.kn, 5e7);
    EXPECT_DOUBLE_EQ(law.ks, 5e7);
    WallMaterial wall;
    wall.normalStiffness = 1e9;
    EXPECT_DOUBLE_EQ(combine(ballast, wall, StiffnessConvention::PerBallSeries).kn, 1e8 * 1e9 / 1.1e9);
}

TEST(Material, PerContactConventionUsesValuesDirectly) {
    Material a, b;
    a.normalStiffness = 1e8;
    b.normalStiffness = 4e7;
    EXPECT_DOUBLE_EQ(combine(a, a, StiffnessConvention::PerContact).kn, 1e8);
    EXPECT_DOUBLE_EQ(combine(a, b, StiffnessConvention::PerContact).kn, 4e7);
    WallMaterial wall;
    wall.normalStiffness = 1e9;
    EXPECT_DOUBLE_EQ(combine(a, wall, StiffnessConvention::PerContact).kn, 1e9);
}

TEST(Material, FrictionIsTheSmallerCoefficient) {
    Material a, b;
    a.friction = 0.5;
    b.friction = 0.3;
    EXPECT_DOUBLE_EQ(combine(a, b, StiffnessConvention::PerContact).mu, 0.3);
}

TEST(Material, DampingRatioReproducesRestitution) {
    for (double e : {0.1, 0.5, 0.9}) {
        const double zeta = dampingRatioForRestitution(e);
        // restitution of a linear spring-dashpot: exp(-pi zeta / sqrt(1 - zeta^2))
        EXPECT_NEAR(std::exp(-std::numbers::pi * zeta / std::sqrt(1 - zeta * zeta)), e, 1e-12);
    }
    EXPECT_EQ(dampingRatioForRestitution(1.0), 0.0);
}

TEST(Material, ValidationNamesTheParameter) {
    auto expectKey = [](const Material& m, const std::string& key) {
        try {
            m.validate();
            FAIL() << "accepted bad " << key;
        } catch (const bdem::InputError& e) {
            EXPECT_EQ(e.key(), key) << e.what();
        }
    };
    Material m;
    m.normalStiffness = -1;
    expectKey(m, "normalStiffness");
    m = Material{};
    m.shearStiffness = -1;
    expectKey(m, "shearStiffness");
    m = Material{};
    m.friction = -0.1;
    expectKey(m, "friction");
    m = Material{};
    m.density = 0;
    expectKey(m, "density");
    m = Material{};
    m.normalRestitution = 1.5;
    expectKey(m, "normalRestitution");
    EXPECT_NO_THROW(Material{}.validate());
}
