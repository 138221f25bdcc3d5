// benchWorkload: the shared peer benchmark (../shared/bench/peers/WORKLOAD.md) on the BallastDEM engine.
//
// Usage: benchWorkload [-input FILE] [-box LX LY LZ] [-threads N] [-steps N] [-relax N] [-energy 0|1]
//                      [-spectral 0|1] [-vector 0|1] [-shuffle SEED] [-spaceOrder 0|1] [-parallel]
// -shuffle puts the spheres in a random order (seed SEED, 0: the file's order), as a rain places them;
// -spaceOrder 1 then renumbers them in space order (core::spatialOrder), as packBed does.
// -parallel (a build with MPI, under mpirun -np P): the engine's steps shared by P processes, with the
// time and bytes of their messages printed; the checksum must be the serial one.
//
// A settled bed of equal spheres, linear contact kn = kt = 1e8 N/m per contact, friction 0.5, normal
// dashpot for restitution 0.5, six flat walls with the same law, gravity, dt = 1e-6 s, skin 0.002 m.
// Prints the timed step loop's throughput (sphere-steps per second) and a checksum of the final state,
// which must not change with the thread count.
#include "bdem/base/Communicator.h"
#include "bdem/base/Error.h"
#include "bdem/base/Log.h"
#include "bdem/base/Progress.h"
#include "bdem/core/Simulation.h"
#include "bdem/core/State.h"
#ifdef BDEM_HAVE_MPI
#include "bdem/parallel/MpiSession.h"
#endif

#include <array>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <optional>
#include <random>
#include <fstream>
#include <iostream>
#include <sstream>
#include <string>

using bdem::core::Vec3;

namespace {

struct Options {
    std::string input = BDEM_DEFAULT_BENCH_INPUT;
    Vec3 box = Vec3(1.1, 0.88, 0.3);
    int threads = 1;
    long steps = 5000;
    long relax = 0;
    bool energy = false;
    bool spectral = true; ///< after the timed steps, what the spectral step estimate costs
    bool vector = true;   ///< the pair law on vector lanes (0: one pair at a time, the same bits)
    unsigned shuffle = 0; ///< seed of a random sphere order (0: the input's)
    bool spaceOrder = false;
    bool parallel = false;
};

[[noreturn]] void usage(const std::string& problem) {
    std::cerr << "benchWorkload: " << problem
              << "\nusage: benchWorkload [-input FILE] [-box LX LY LZ] [-threads N] [-steps N] [-relax N] "
                 "[-energy 0|1] [-spectral 0|1] [-vector 0|1] [-shuffle SEED] [-spaceOrder 0|1] [-parallel]\n";
    std::exit(1);
}

Options parse(int argc, char** argv) {
    Options o;
    for (int k = 1; k < argc; ++k) {
        const std::string a = argv[k];
        auto next = [&]() -> std::string {
            if (k + 1 >= argc) usage("missing value after " + a);
            return argv[++k];
        };
        try {
            if (a == "-input") o.input = next();
            else if (a == "-box") {
                for (int d = 0; d < 3; ++d) o.box[d] = std::stod(next());
            } else if (a == "-threads") o.threads = std::stoi(next());
            else if (a == "-steps") o.steps = std::stol(next());
            else if (a == "-relax") o.relax = std::stol(next());
            else if (a == "-energy") o.energy = std::stoi(next()) != 0;
            else if (a == "-spectral") o.spectral = std::stoi(next()) != 0;
            else if (a == "-vector") o.vector = std::stoi(next()) != 0;
            else if (a == "-shuffle") o.shuffle = static_cast<unsigned>(std::stoul(next()));
            else if (a == "-spaceOrder") o.spaceOrder = std::stoi(next()) != 0;
            else if (a == "-parallel") o.parallel = true;
            else if (a == "-help" || a == "--help") usage("help");
            else usage("unknown option " + a);
        } catch (const std::logic_error&) {
            usage("bad number for " + a);
        }
    }
    if (o.threads < 1 || o.steps < 1 || o.relax < 0) usage("threads and steps must be >= 1, relax >= 0");
    return o;
}

std::uint64_t fnv1a(std::uint64_t hash, const void* data, std::size_t bytes) {
    const auto* p = static_cast<const unsigned char*>(data);
    for (std::size_t k = 0; k < bytes; ++k) hash = (hash ^ p[k]) * 1099511628211ull;
    return hash;
}

} // namespace

int main(int argc, char** argv) {
    const Options opt = parse(argc, argv);
#ifdef BDEM_HAVE_MPI
    std::optional<bdem::parallel::MpiSession> mpi;
    if (opt.parallel) {
        mpi.emplace(argc, argv);
        if (mpi->rank() != 0) {
            bdem::core::Simulation::serveParallelSteps();
            return 0;
        }
    }
#else
    if (opt.parallel) usage("-parallel needs a build with MPI");
#endif
    struct ReleaseHelpers {
        ~ReleaseHelpers() { bdem::core::Simulation::endParallelRun(); }
    } releaseHelpers;
    const int processes = bdem::parallelCommunicator() ? bdem::parallelCommunicator()->size() : 1;
    try {
        bdem::core::Simulation sim;
        bdem::core::Settings settings;
        settings.gravity = Vec3(0, 0, -9.81);
        settings.neighbourSkin = 0.002;
        settings.stiffnessConvention = bdem::core::StiffnessConvention::PerContact;
        settings.threads = opt.threads;
        settings.trackEnergy = opt.energy;
        sim.setSettings(settings);
        sim.setVectorKernel(opt.vector);

        bdem::core::Material grain;
        grain.name = "benchSphere";
        grain.normalStiffness = grain.shearStiffness = 1e8;
        grain.friction = 0.5;
        grain.density = 2600;
        grain.normalRestitution = 0.5;
        const int material = sim.addMaterial(grain);

        std::ifstream in(opt.input);
        if (!in) usage("cannot open input file '" + opt.input + "'");
        std::string line;
        long lineNo = 0;
        std::vector<std::array<double, 7>> spheres;
        while (std::getline(in, line)) {
            ++lineNo;
            if (line.empty() || line[0] == '#') continue;
            std::istringstream fields(line);
            std::array<double, 7> v;
            if (!(fields >> v[0] >> v[1] >> v[2] >> v[3] >> v[4] >> v[5] >> v[6]))
                usage(opt.input + ":" + std::to_string(lineNo) + ": expected 'x y z r vx vy vz'");
            spheres.push_back(v);
        }
        if (opt.shuffle != 0) {
            std::mt19937_64 rng(opt.shuffle);
            for (std::size_t k = spheres.size(); k > 1; --k) std::swap(spheres[k - 1], spheres[rng() % k]);
        }
        for (const auto& v : spheres) sim.addSphere(Vec3(v[0], v[1], v[2]), v[3], material, Vec3(v[4], v[5], v[6]));
        std::vector<std::array<double, 7>>().swap(spheres); // the input's copy would count in the peak memory
        bdem::core::WallMaterial wall;
        wall.normalStiffness = wall.shearStiffness = 1e8;
        wall.friction = 0.5;
        wall.normalRestitution = 0.5;
        for (int d = 0; d < 3; ++d) {
            Vec3 normal = Vec3::Zero();
            normal[d] = 1;
            sim.addPlane(std::string("low") + "xyz"[d], Vec3::Zero(), normal, wall);
            Vec3 top = Vec3::Zero();
            top[d] = opt.box[d];
            sim.addPlane(std::string("high") + "xyz"[d], top, -normal, wall);
        }
        if (opt.spaceOrder) {
            bdem::core::State state = sim.saveState();
            state.prepared = false; // not stepped yet: no history
            bdem::core::spatialOrder(state);
            sim.loadState(state);
        }
        sim.setTimeStep(1e-6);
        const double critical = sim.criticalTimeStep();
        std::printf("spheres %zu, processes %d, threads %d, steps %ld (relax %ld), energy ledger %s, pair law %s\n", sim.sphereCount(),
                    processes, opt.threads, opt.steps, opt.relax, opt.energy ? "on" : "off", opt.vector ? "on vector lanes" : "one pair at a time");
        std::printf("sphere order: %s%s\n", opt.shuffle != 0 ? ("shuffled (seed " + std::to_string(opt.shuffle) + ")").c_str() : "the input's",
                    opt.spaceOrder ? ", then renumbered in space order" : "");
        std::printf("time step %.3g s = %.2f of the critical step %.3g s\n", sim.timeStep(),
                    sim.timeStep() / critical, critical);
        if (opt.relax > 0) sim.step(opt.relax);
        const std::int64_t buildsBefore = sim.neighbourBuilds();
        bdem::setPhaseTiming(true);
        bdem::core::parallelTraffic() = {};
        bdem::Stopwatch clock;
        sim.step(opt.steps);
        const double seconds = clock.seconds();
        bdem::setPhaseTiming(false);
        if (processes > 1) {
            const bdem::core::ParallelTraffic& t = bdem::core::parallelTraffic();
            const double perStep = 1.0 / static_cast<double>(opt.steps);
            std::printf("messages (process 0): per step %.3g ms and %.3g MB exchanged; state rounds %lld (%.3g s, %.3g MB); "
                        "state out and back %.3g s (%.3g MB); the rest of the loop %.3g ms per step\n",
                        1e3 * t.stepSeconds * perStep, 1e-6 * t.stepBytes * perStep, static_cast<long long>(t.shares),
                        t.shareSeconds, 1e-6 * t.shareBytes, t.replicaSeconds, 1e-6 * t.replicaBytes,
                        1e3 * (seconds - t.stepSeconds - t.shareSeconds - t.replicaSeconds) * perStep);
        }

        std::uint64_t hash = 1469598103934665603ull;
        for (std::size_t s = 0; s < sim.sphereCount(); ++s) {
            hash = fnv1a(hash, sim.positions()[s].data(), 3 * sizeof(double));
            hash = fnv1a(hash, sim.velocities()[s].data(), 3 * sizeof(double));
            hash = fnv1a(hash, sim.angularVelocities()[s].data(), 3 * sizeof(double));
        }
        const auto stats = sim.contactStatistics();
        std::printf("loop %.3f s, neighbour rebuilds %lld, contacts %zu sphere + %zu wall of %zu candidate pairs, floor "
                    "force %.6g N\n",
                    seconds, static_cast<long long>(sim.neighbourBuilds() - buildsBefore), stats.sphereContacts,
                    stats.wallContacts, sim.candidatePairCount(), sim.walls()[4].force.z());
        if (opt.energy) {
            const auto e = sim.energy();
            std::printf("energy: kinetic %.4g J, strain %.4g J, dashpot loss %.4g J, friction loss %.4g J, "
                        "residual %.3g J\n",
                        e.kinetic, e.contactStrain, e.dashpotDissipated, e.frictionDissipated, e.residual());
        }
        std::printf("time per phase: %s\n", bdem::phaseShares(seconds).c_str());
        std::printf("throughput %.6g\n", static_cast<double>(sim.sphereCount()) * static_cast<double>(opt.steps) / seconds);
        std::printf("checksum %016llx\n", static_cast<unsigned long long>(hash));
        if (!opt.spectral) return 0;
        // what the spectral step limit (Settings::stepLimit) would cost at each rebuild: a cold estimate,
        // then a warm one from its vector, in units of one step of the loop above
        const double stepSeconds = seconds / static_cast<double>(std::max<long>(1, opt.steps));
        for (const char* start : {"cold", "warm"}) {
            bdem::Stopwatch estimateClock;
            const bdem::core::SpectralStep spectral = sim.spectralTimeStep(200, 1e-4);
            const double estimateSeconds = estimateClock.seconds();
            std::printf("spectral step (%s start) %.4g s = %.2f times the bound, %d iterations, %.3f s = %.1f steps\n", start,
                        spectral.criticalStep, spectral.criticalStep / sim.criticalTimeStep(), spectral.iterations,
                        estimateSeconds, estimateSeconds / stepSeconds);
        }
        bdem::core::Settings spectralLimit = sim.settings();
        spectralLimit.stepLimit = bdem::core::StepLimit::Spectral;
        sim.setSettings(spectralLimit);
        bdem::Stopwatch limitClock;
        const double limit = sim.limitingTimeStep();
        const double limitSeconds = limitClock.seconds();
        std::printf("spectral limit with its margins %.4g s = %.2f times the bound, %.3f s = %.1f steps per rebuild\n", limit,
                    limit / sim.criticalTimeStep(), limitSeconds, limitSeconds / stepSeconds);
    } catch (const bdem::Error& e) {
        std::cerr << "benchWorkload: " << e.what() << '\n';
        return 1;
    }
    return 0;
}
