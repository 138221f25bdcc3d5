// Bad parameters are refused with an error that names the parameter and its allowed range.
#include "SceneHelpers.h"

#include "bdem/base/Error.h"

#include <gtest/gtest.h>

using namespace bdem;
using namespace bdem::test;

namespace {
template <class F>
void expectInputError(F&& f, const std::string& key, const std::string& range = "") {
    try {
        f();
        ADD_FAILURE() << "accepted a bad '" << key << "'";
    } catch (const InputError& e) {
        const std::string text = e.what();
        EXPECT_NE(text.find(key), std::string::npos) << text;
        if (!range.empty()) {
            EXPECT_NE(text.find(range), std::string::npos) << text;
        }
    }
}
} // namespace

TEST(Validation, SphereParameters) {
    core::Simulation sim;
    const int m = sim.addMaterial(material(1e6, 1e6, 0.5));
    expectInputError([&] { sim.addSphere(Vec3::Zero(), 0.0, m); }, "radius", "(0, inf)");
    expectInputError([&] { sim.addSphere(Vec3::Zero(), -0.01, m); }, "radius");
    expectInputError([&] { sim.addSphere(Vec3::Zero(), 0.01, 5); }, "material", "[0, 1)");
    expectInputError([&] { sim.addMaterial(material(-1e6, 1e6, 0.5)); }, "normalStiffness", "(0, inf)");
    expectInputError([&] { sim.addMaterial(material(1e6, -1, 0.5)); }, "shearStiffness", "[0, inf)");
    expectInputError([&] { sim.addMaterial(material(1e6, 1e6, -0.5)); }, "friction", "[0, inf)");
    expectInputError([&] { sim.addMaterial(material(1e6, 1e6, 0.5, 0.0)); }, "density", "(0, inf)");
}

TEST(Validation, SettingsParameters) {
    core::Simulation sim;
    core::Settings s;
    s.localDamping = 1.0;
    expectInputError([&] { sim.setSettings(s); }, "localDamping", "[0, 1)");
    s.localDamping = -0.1;
    expectInputError([&] { sim.setSettings(s); }, "localDamping", "[0, 1)");
    s = core::Settings{};
    s.threads = 0;
    expectInputError([&] { sim.setSettings(s); }, "threads");
    s = core::Settings{};
    s.neighbourSkin = -1e-3;
    expectInputError([&] { sim.setSettings(s); }, "neighbourSkin");
}

TEST(Validation, BondsAndClumps) {
    core::Simulation sim;
    const int m = sim.addMaterial(material(1e6, 1e6, 0.5));
    const int a = sim.addSphere(Vec3::Zero(), 0.01, m);
    const int b = sim.addSphere(Vec3(0.02, 0, 0), 0.01, m);
    const int far = sim.addSphere(Vec3(0.1, 0, 0), 0.01, m);
    expectInputError([&] { sim.addBond(a, b, core::BondStrength{-1.0, 10.0}); }, "normalStrength", "(0, inf)");
    expectInputError([&] { sim.addBond(a, b, core::BondStrength{10.0, 0.0}); }, "shearStrength");
    expectInputError([&] { sim.addBond(a, far, core::BondStrength{}); }, "not touching");
    EXPECT_NO_THROW(sim.addBond(a, b, core::BondStrength{}));
    core::MassProperties massless;
    massless.mass = 0;
    expectInputError([&] { sim.addClump({Vec3(1, 1, 1)}, {0.01}, m, &massless); }, "mass");
}

TEST(Validation, WallsAndServo) {
    core::Simulation sim;
    expectInputError([&] { sim.addPlane("floor", Vec3::Zero(), Vec3::Zero(), wallMaterial(1e6, 1e6, 0.5)); },
                     "normal");
    expectInputError([&] { sim.addPlane("floor", Vec3::Zero(), Vec3::UnitZ(), wallMaterial(-1, 1e6, 0.5)); },
                     "normalStiffness");
    const int w = sim.addPlane("plate", Vec3::Zero(), -Vec3::UnitZ(), wallMaterial(1e6, 1e6, 0.5));
    expectInputError([&] { sim.setWallServo(w, Vec3::UnitZ(), 100.0, -1.0, 0.1); }, "gain");
    expectInputError(
        [&] { sim.addMesh("flat", {{Vec3::Zero(), Vec3::UnitX(), Vec3(2, 0, 0)}}, wallMaterial(1e6, 1e6, 0.5)); },
        "degenerate");
}

TEST(Validation, TimeStepAboveCriticalIsRefusedWithTheCriticalValue) {
    core::Simulation sim;
    sim.setSettings(settings(Vec3(0, 0, -9.81)));
    const int m = sim.addMaterial(material(1e6, 1e6, 0.5));
    sim.addPlane("floor", Vec3::Zero(), Vec3::UnitZ(), wallMaterial(1e6, 1e6, 0.5));
    sim.addSphere(Vec3(0, 0, 0.0099), 0.01, m);
    const double critical = sim.criticalTimeStep();
    ASSERT_TRUE(std::isfinite(critical));
    expectInputError([&] { sim.setTimeStep(1.5 * critical); }, "timeStep", formatNumber(critical));
    EXPECT_NO_THROW(sim.setTimeStep(0.9 * critical));
    expectInputError([&] { sim.setTimeStep(-1.0); }, "timeStep");
    expectInputError([&] { sim.setAutomaticTimeStep(1.5); }, "timeStepSafety", "(0, 1]");
}
