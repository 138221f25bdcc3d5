// restReport: is a stage's bed at rest, and if not, what moves? Steps the stage's state on at its own
// settings and reports, at even intervals, what the unbalanced-force ratio alone hides: the creep of the
// bed's centroid, the outward and vertical motion of its outer particles against its inner ones, the
// contact force means with and without the outliers that inflate the ratio's denominator (a particle
// jammed between two walls), and the bodies with the largest net force. doc/engine.md ("Why the small
// beds reach the ratio") is what it found.
//
// Usage: restReport [-threads N] STAGE_FOLDER [STEPS [REPORTS [SAFETY [DAMPING [FRICTION_FACTOR]]]]]   (default 100000
// steps, 5 reports, the automatic step at the tools' default safety 0.5, the state's local damping and
// particle friction; the state's other settings as saved). SAFETY, DAMPING and FRICTION_FACTOR (times
// every sphere material's friction) tell what a creep is: one that scales with the step is numerical,
// one that the damping slows and more friction stops is a frictional flow the damping only resists.
// It ends with the step loop's speed (1 thread, or -threads N) and its time per phase: a bench of a
// tool's own bed.
#include "bdem/base/Error.h"
#include "bdem/base/Log.h"
#include "bdem/base/Progress.h"
#include "bdem/caseio/StateFile.h"
#include "bdem/core/Simulation.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <iostream>
#include <map>
#include <string>
#include <vector>

namespace {

using bdem::core::Vec3;

// a free particle: a bonded cluster (one group), a rigid clump or a lone sphere
struct Body {
    Vec3 netForce = Vec3::Zero(), massMoment = Vec3::Zero(), momentum = Vec3::Zero();
    double mass = 0;
    Vec3 centroid() const { return massMoment / mass; }
    Vec3 velocity() const { return momentum / mass; }
};

std::vector<Body> freeBodies(const bdem::core::Simulation& sim) {
    const Vec3 g = sim.settings().gravity;
    std::map<std::int64_t, Body> byId;
    for (std::size_t s = 0; s < sim.sphereCount(); ++s) {
        const int sphere = static_cast<int>(s);
        if (sim.sphereClump(sphere) >= 0) continue;
        const std::int64_t id = sim.sphereGroup(sphere) >= 0 ? sim.sphereGroup(sphere) : -1 - static_cast<std::int64_t>(s);
        Body& b = byId[id];
        const double m = sim.sphereMass(sphere);
        b.netForce += sim.contactForces()[s] + m * g;
        b.massMoment += m * sim.positions()[s];
        b.momentum += m * sim.velocities()[s];
        b.mass += m;
    }
    std::vector<Body> bodies;
    for (const auto& [id, b] : byId) bodies.push_back(b);
    for (std::size_t c = 0; c < sim.clumpCount(); ++c) {
        const int clump = static_cast<int>(c);
        Body b;
        b.mass = sim.clumpMass(clump);
        b.netForce = sim.clumpForce(clump) + b.mass * g;
        b.massMoment = b.mass * sim.clumpPosition(clump);
        b.momentum = b.mass * sim.clumpVelocity(clump);
        bodies.push_back(b);
    }
    return bodies;
}

void reportContacts(const bdem::core::State& state) {
    double pairSum = 0, wallSum = 0, largestWall = 0;
    std::size_t pairs = 0, walls = 0;
    for (std::size_t i = 0; i + 1 < state.pairStart.size(); ++i)
        for (int p = state.pairStart[i]; p < state.pairStart[i + 1]; ++p) {
            const std::size_t j = static_cast<std::size_t>(state.pairJ[static_cast<std::size_t>(p)]);
            if (state.pairBond[static_cast<std::size_t>(p)] >= 0 || (state.group[i] >= 0 && state.group[i] == state.group[j])) continue;
            const double f = state.pairForce[static_cast<std::size_t>(p)].norm();
            if (f > 0) pairSum += f, ++pairs;
        }
    for (const Vec3& force : state.wallContactForce)
        if (force.norm() > 0) wallSum += force.norm(), ++walls, largestWall = std::max(largestWall, force.norm());
    const double pairMean = pairs ? pairSum / static_cast<double>(pairs) : 0.0;
    // what the mean would be without the wall contacts that carry ten times a particle contact's mean
    double outlierSum = 0;
    std::size_t outliers = 0;
    for (const Vec3& force : state.wallContactForce)
        if (force.norm() > 10 * pairMean) outlierSum += force.norm(), ++outliers;
    const double all = static_cast<double>(pairs + walls);
    std::printf("  contacts: %zu between particles, mean %.3g N; %zu with walls, mean %.3g N, largest %.3g N\n", pairs, pairMean,
                walls, walls ? wallSum / static_cast<double>(walls) : 0.0, largestWall);
    std::printf("  mean contact force %.3g N; without the %zu wall contacts over ten times the particle mean %.3g N\n",
                all > 0 ? (pairSum + wallSum) / all : 0.0, outliers,
                all > static_cast<double>(outliers) ? (pairSum + wallSum - outlierSum) / (all - static_cast<double>(outliers)) : 0.0);
}

/// Argument k as a number in [low, high], or an error that names it and its range (not std::stod's bare
/// "stod"). The error gives the argument's name, not its position, which -threads would shift.
double numberArgument(char** argv, int k, const char* name, double low, double high) {
    const std::string text = argv[k];
    std::size_t used = 0;
    double value = NAN;
    try {
        value = std::stod(text, &used);
    } catch (const std::exception&) {
        used = 0;
    }
    if (used == 0 || used != text.size() || !(value >= low && value <= high))
        throw bdem::InputError(std::string("restReport: ") + name + " is '" + text + "'; allowed: a number in [" +
                               bdem::formatNumber(low) + ", " + bdem::formatNumber(high) + "]");
    return value;
}

} // namespace

int main(int argc, char** argv) {
    // -threads N, first: the step loop on N threads (the results are the same for any N)
    int threads = 1;
    if (argc > 2 && std::string(argv[1]) == "-threads") {
        try {
            threads = static_cast<int>(std::lround(numberArgument(argv, 2, "-threads", 1, 256)));
        } catch (const std::exception& e) {
            std::cerr << e.what() << "\n";
            return 1;
        }
        argv += 2;
        argc -= 2;
    }
    if (argc < 2) {
        std::cerr << "usage: restReport [-threads N] STAGE_FOLDER [STEPS [REPORTS [SAFETY [DAMPING [FRICTION_FACTOR]]]]]\n";
        return 2;
    }
    try {
        const long steps = argc > 2 ? std::lround(numberArgument(argv, 2, "STEPS", 1, 1e12)) : 100000;
        const long reports = argc > 3 ? std::lround(numberArgument(argv, 3, "REPORTS", 1, 1e6)) : 5;
        // each report interval takes steps / reports whole steps: at least one, or no time is measured
        if (reports > steps)
            throw bdem::InputError("restReport: REPORTS is " + std::to_string(reports) + "; allowed: at most STEPS (" +
                                   std::to_string(steps) + ")");
        const double safety = argc > 4 ? numberArgument(argv, 4, "SAFETY", 1e-3, 1) : 0.5; // the tools' run.timeStepSafety
        const double damping = argc > 5 ? numberArgument(argv, 5, "DAMPING", 0, 0.999) : NAN;
        const double frictionFactor = argc > 6 ? numberArgument(argv, 6, "FRICTION_FACTOR", 0, 1e3) : 1;
        bdem::core::Simulation sim;
        bdem::core::State saved = bdem::caseio::readState(argv[1]);
        if (argc > 6)
            for (bdem::core::Material& material : saved.materials) material.friction *= frictionFactor;
        sim.loadState(saved);
        bdem::core::Settings settings = sim.settings();
        if (argc > 5) settings.localDamping = damping;
        settings.threads = threads;
        sim.setSettings(settings);
        sim.setAutomaticTimeStep(safety);
        std::printf("%s: %zu spheres, %zu clumps, step %.3g s, local damping %.2f, friction %.3g\n", argv[1], sim.sphereCount(),
                    sim.clumpCount(), sim.timeStep(), sim.settings().localDamping,
                    sim.materials().empty() ? 0.0 : sim.materials().front().friction);
        double previousHeight = NAN, previousTime = sim.time();
        double stepSeconds = 0;
        bdem::setPhaseTiming(true);
        for (long r = 0; r <= reports; ++r) {
            if (r > 0) {
                bdem::Stopwatch clock;
                sim.step(steps / reports);
                stepSeconds += clock.seconds();
            }
            std::vector<Body> bodies = freeBodies(sim);
            if (bodies.empty()) throw bdem::InputError(std::string(argv[1]) + ": no free body to report on");
            double mass = 0, height = 0, widest = 0;
            for (const Body& b : bodies) mass += b.mass, height += b.massMoment.z(), widest = std::max(widest, std::abs(b.centroid().x()));
            height /= mass;
            // the outer particles: the outer third of the bed's half width, where the slopes are
            double outerMass = 0, outward = 0, outerDown = 0, innerMass = 0, innerDown = 0;
            for (const Body& b : bodies) {
                const Vec3 x = b.centroid(), v = b.velocity();
                if (std::abs(x.x()) > 2.0 / 3.0 * widest) {
                    outerMass += b.mass;
                    outward += b.mass * (x.x() >= 0 ? v.x() : -v.x());
                    outerDown += b.mass * v.z();
                } else {
                    innerMass += b.mass;
                    innerDown += b.mass * v.z();
                }
            }
            std::printf("t = %.6g s  ratio %.4g  kinetic %.3g J  centroid z %.9g m", sim.time(), sim.particleUnbalancedForceRatio(),
                        sim.energy().kinetic, height);
            if (r > 0) std::printf("  (%.3g m/s)", (height - previousHeight) / (sim.time() - previousTime));
            std::printf("\n  outer particles: outward %.3g m/s, vertical %.3g m/s; inner: vertical %.3g m/s\n",
                        outerMass > 0 ? outward / outerMass : 0.0, outerMass > 0 ? outerDown / outerMass : 0.0,
                        innerMass > 0 ? innerDown / innerMass : 0.0);
            reportContacts(sim.saveState());
            std::sort(bodies.begin(), bodies.end(), [](const Body& a, const Body& b) { return a.netForce.norm() > b.netForce.norm(); });
            const Vec3 g = sim.settings().gravity;
            for (std::size_t k = 0; k < std::min<std::size_t>(3, bodies.size()); ++k) {
                const Vec3 x = bodies[k].centroid(), v = bodies[k].velocity();
                std::printf("  net force %.3g N (weight %.3g N) at %.4f %.4f %.4f m, velocity %.2e %.2e %.2e m/s\n", bodies[k].netForce.norm(),
                            bodies[k].mass * g.norm(), x.x(), x.y(), x.z(), v.x(), v.y(), v.z());
            }
            previousHeight = height;
            previousTime = sim.time();
        }
        // the step loop alone: a bench of the stage's own bed (doc/engine.md, "Performance")
        const double sphereSteps = static_cast<double>(steps / reports * reports) * static_cast<double>(sim.sphereCount());
        std::printf("step loop (%d thread%s): %.3g s, %.3g sphere-steps/s; time per phase: %s\n", threads, threads > 1 ? "s" : "",
                    stepSeconds, sphereSteps / stepSeconds,
                    bdem::phaseShares(stepSeconds).c_str());
        return 0;
    } catch (const std::exception& e) {
        std::cerr << argv[1] << ": " << e.what() << "\n";
        return 1;
    }
}
