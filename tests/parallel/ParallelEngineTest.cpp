// The engine's steps shared by several MPI processes (Simulation::step under -parallel) give the serial
// run's state to the bit. Run under mpirun: process 0 runs each scene twice, shared by every process
// and then on its own (the communicator set aside), and compares every table of the two states; the
// other processes serve process 0's steps. Scenes: the every-feature scene (bonds that break, friction,
// dashpots, damping, plane and mesh walls, a clump, here with a load), and a bay with a mirror plane, a
// periodic axis, bonded pairs, a servo roof and a sleeper-sized clump with a load (which every process
// integrates), in several step() calls, with and without a change of the state between them. Also: too
// many processes for a scene is refused by name, and the refusal leaves the processes ready for the
// next run.
#include "SceneHelpers.h"
#include "bdem/base/Communicator.h"
#include "bdem/base/Error.h"
#include "bdem/core/State.h"
#include "bdem/parallel/MpiSession.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <memory>
#include <string>

using namespace bdem;
using namespace bdem::test;

namespace {

std::shared_ptr<Communicator> world;

int processes() { return world ? world->size() : 1; }

/// Every column of a state as its name and its bytes, in declaration order.
struct CollectColumns {
    std::vector<std::pair<std::string, std::string>>& out;
    template <class T>
    static void append(std::string& bytes, const T& value) {
        if constexpr (std::is_same_v<T, std::string>) bytes += value + '\0';
        else bytes.append(reinterpret_cast<const char*>(&value), sizeof(T));
    }
    template <class T>
    void operator()(core::Column<T> c) const {
        std::string bytes;
        for (const T& v : c.values) append(bytes, v);
        out.emplace_back(c.info.name, std::move(bytes));
    }
    template <class Row, class T>
    void operator()(const core::Field<Row, T>& f) const {
        std::string bytes;
        for (Row& row : f.rows) append(bytes, f.at(row));
        out.emplace_back(f.info.name, std::move(bytes));
    }
    template <class T>
    void operator()(const core::Value<T>& v) const {
        std::string bytes;
        append(bytes, v.value);
        out.emplace_back(v.info.name, std::move(bytes));
    }
};

/// The name of the first column in which the two states differ, or "" when every byte agrees.
std::string firstDifference(core::State a, core::State b) {
    std::vector<std::pair<std::string, std::string>> columnsA, columnsB;
    core::forEachColumn(a, CollectColumns{columnsA});
    core::forEachColumn(b, CollectColumns{columnsB});
    for (std::size_t k = 0; k < columnsA.size(); ++k)
        if (columnsA[k] != columnsB[k]) return columnsA[k].first;
    return {};
}

void loadOnClump(core::Simulation& sim, int clump, double amplitude) {
    sim.setClumpLoad(clump, [amplitude](double t, const Vec3&, const core::Quat&, Vec3& force, Vec3& torque) {
        force = Vec3(0.1 * amplitude, 0, -amplitude * (1.0 + std::sin(200.0 * t)));
        torque = Vec3(0, 0.01 * amplitude, 0);
    });
}

using Build = void (*)(core::Simulation&, int threads);

void everyFeature(core::Simulation& sim, int threads) {
    const int clump = buildEveryFeatureScene(sim, threads);
    loadOnClump(sim, clump, 0.5);
    sim.setAutomaticTimeStep(0.5);
}

/// Half of a periodic bay: a mirror plane at x = 0, periodic along y, a floor, a right wall, a roof
/// held at a force by its servo, a lattice, bonded pairs that break, and a clump of 90 members (more than
/// a block's share: every process integrates it) under a load.
void symmetricBay(core::Simulation& sim, int threads) {
    core::Settings s = settings(Vec3(0, 0, -9.81), 0.05, threads);
    s.mirrorPlanes = 1;
    s.mirrorLower = Vec3::Zero();
    s.periodicAxis = 1;
    s.periodicOrigin = 0.0;
    s.periodicLength = 0.12;
    sim.setSettings(s);
    const double k = 1e6;
    const int m = sim.addMaterial(material(k, k, 0.5, 2600, 0.6));
    const core::WallMaterial wall = wallMaterial(k, k, 0.4, 0.6);
    sim.addPlane("floor", Vec3::Zero(), Vec3::UnitZ(), wall);
    sim.addPlane("right", Vec3(0.11, 0, 0), -Vec3::UnitX(), wall);
    const int roof = sim.addPlane("roof", Vec3(0, 0, 0.16), -Vec3::UnitZ(), wall);
    sim.setWallServo(roof, -Vec3::UnitZ(), 2.0, 1e-3, 0.2);
    addLattice(sim, m, 5, 6, 3, Vec3(0.012, 0.01, 0.015), 0.02, 0.006, 0.008, 0.001, 0.4, 21);
    for (int d = 0; d < 12; ++d) {
        const Vec3 c(0.015 + 0.03 * (d % 3), 0.01 + 0.028 * (d / 3), 0.085);
        const int a = sim.addSphere(c, 0.005, m, Vec3(-0.5, 0.3, -1.0));
        const int b = sim.addSphere(c + Vec3(0.01, 0, 0), 0.005, m, Vec3(-0.5, 0.3, -1.0), 100 + d);
        sim.addBond(a, b, core::BondStrength{0.3, 0.3});
    }
    std::vector<Vec3> members;
    for (int i = 0; i < 15; ++i)
        for (int j = 0; j < 6; ++j) members.emplace_back(0.01 + 0.006 * i, 0.03 + 0.006 * j, 0.125);
    const int sleeper = sim.addClump(members, std::vector<double>(members.size(), 0.004), m);
    loadOnClump(sim, sleeper, 3.0);
    sim.setAutomaticTimeStep(0.5);
}

/// The scene stepped `steps` in `calls` step() calls, shared by the processes or (alone) not.
/// With `nudge`, the first sphere's velocity is changed between calls (the processes must take the
/// changed state, not go on with the one they hold).
core::State run(Build build, int threads, int steps, int calls, bool alone, std::size_t* breaks = nullptr,
                bool nudge = false) {
    struct SetAside {
        bool alone;
        explicit SetAside(bool a) : alone(a) {
            if (alone) setParallelCommunicator(nullptr);
        }
        ~SetAside() {
            if (alone) setParallelCommunicator(world);
        }
    } setAside(alone);
    core::Simulation sim;
    build(sim, threads);
    for (int c = 0; c < calls; ++c) {
        sim.step(steps / calls);
        if (nudge && c % 2 == 0) sim.setSphereVelocity(0, Vec3(0.2, 0.1 * c, -0.3), Vec3(5.0, 0, 0));
    }
    if (breaks) *breaks = sim.bondBreaks().size();
    return sim.saveState();
}

} // namespace

TEST(ParallelSteps, TheEveryFeatureSceneIsTheSerialOneToTheBit) {
    ASSERT_GE(processes(), 2) << "run this test under mpirun -np 2 or more";
    std::size_t breaks = 0;
    const core::State serial = run(everyFeature, 1, 6000, 3, true, &breaks);
    ASSERT_GT(breaks, 0u) << "the scene should break bonds";
    for (int threads : {1, 2}) {
        const core::State shared = run(everyFeature, threads, 6000, 3, false);
        EXPECT_EQ(firstDifference(serial, shared), "") << processes() << " processes of " << threads << " threads";
    }
}

TEST(ParallelSteps, AMirroredPeriodicBayWithAServoAndALoadedSleeperIsTheSerialOneToTheBit) {
    ASSERT_GE(processes(), 2);
    std::size_t breaks = 0;
    const core::State serial = run(symmetricBay, 1, 8000, 4, true, &breaks);
    ASSERT_GT(breaks, 0u) << "the bay should break bonds";
    EXPECT_GT(serial.mirrorI.size(), 0u) << "no sphere meets a mirror image";
    const core::State shared = run(symmetricBay, 2, 8000, 4, false);
    EXPECT_EQ(firstDifference(serial, shared), "") << processes() << " processes";
    // the steps of one call go on from the state the processes hold; a state changed between calls is sent again
    const core::State nudgedSerial = run(symmetricBay, 1, 8000, 8, true, nullptr, true);
    EXPECT_NE(firstDifference(serial, nudgedSerial), "") << "the nudge changed nothing";
    EXPECT_EQ(firstDifference(nudgedSerial, run(symmetricBay, 1, 8000, 8, false, nullptr, true)), "")
        << processes() << " processes, the state changed between calls";
}

TEST(ParallelSteps, TheComparisonSeesADifference) {
    // guards the two tests above against comparing something that never changes
    const core::State a = run(symmetricBay, 1, 400, 1, true), b = run(symmetricBay, 1, 401, 1, true);
    EXPECT_NE(firstDifference(a, b), "");
}

TEST(ParallelSteps, MoreProcessesThanTheSpheresCanBeCutIntoAreRefusedByName) {
    ASSERT_GE(processes(), 2);
    core::Simulation sim;
    sim.setSettings(settings(Vec3(0, 0, -9.81)));
    const int m = sim.addMaterial(material(1e5, 1e5, 0.5));
    sim.addSphere(Vec3(0, 0, 0.01), 0.005, m);
    sim.addPlane("floor", Vec3::Zero(), Vec3::UnitZ(), wallMaterial(1e5, 1e5, 0.5));
    sim.setTimeStep(1e-6);
    try {
        sim.step(10);
        FAIL() << "one sphere on " << processes() << " processes was not refused";
    } catch (const InputError& e) {
        EXPECT_NE(std::string(e.what()).find("processes for 1 spheres"), std::string::npos) << e.what();
    }
    // the processes wait for the next run, which goes on as usual
    std::size_t breaks = 0;
    const core::State serial = run(everyFeature, 1, 600, 1, true, &breaks);
    EXPECT_EQ(firstDifference(serial, run(everyFeature, 1, 600, 1, false)), "");
}

int main(int argc, char** argv) {
    parallel::MpiSession mpi(argc, argv);
    if (mpi.rank() != 0) {
        core::Simulation::serveParallelSteps();
        return 0;
    }
    world = sharedParallelCommunicator();
    ::testing::InitGoogleTest(&argc, argv);
    const int result = RUN_ALL_TESTS();
    core::Simulation::endParallelRun();
    world.reset();
    return result;
}
