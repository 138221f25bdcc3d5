// benchStepLimit: the stability limits of a stage's state, as the tools' beds have them.
//
// Usage: benchStepLimit STAGE_FOLDER [STAGE_FOLDER ...]
//
// For each state: the bound criticalTimeStep() (a sum over every neighbour candidate, what the tools use
// today), the spectral estimate of the contacts that touch (power iteration, cold then warm start) and
// the limit the automatic step takes with Settings::stepLimit = Spectral (the estimate with its
// margins), with what each costs in units of one step of the state's own scene.
#include "bdem/base/Error.h"
#include "bdem/base/Log.h"
#include "bdem/caseio/StateFile.h"
#include "bdem/core/Simulation.h"

#include <algorithm>
#include <cstdint>
#include <cstdio>
#include <iostream>

int main(int argc, char** argv) {
    if (argc < 2) {
        std::cerr << "usage: benchStepLimit STAGE_FOLDER [STAGE_FOLDER ...]\n";
        return 2;
    }
    try {
        for (int a = 1; a < argc; ++a) {
            bdem::core::Simulation sim;
            sim.loadState(bdem::caseio::readState(argv[a]));
            // how often the runs that made the state rebuilt (the state carries its counters)
            const double stepsPerRebuild =
                static_cast<double>(sim.stepCount()) / static_cast<double>(std::max<std::int64_t>(1, sim.neighbourBuilds()));
            bdem::core::Settings settings = sim.settings();
            settings.threads = 1;
            sim.setSettings(settings);
            bdem::Stopwatch boundClock;
            const double bound = sim.criticalTimeStep();
            const double boundSeconds = boundClock.seconds();
            if (!(sim.timeStep() > 0)) sim.setTimeStep(0.5 * bound);
            bdem::Stopwatch stepClock;
            sim.step(20);
            const double stepSeconds = stepClock.seconds() / 20;
            std::printf("%s: %zu spheres, %zu clumps, %zu bonds; one step %.3g s (1 thread)\n", argv[a], sim.sphereCount(),
                        sim.clumpCount(), sim.bonds().size(), stepSeconds);
            std::printf("  bound %.4g s (%.1f steps to compute)\n", bound, boundSeconds / stepSeconds);
            for (const char* start : {"cold", "warm"}) {
                bdem::Stopwatch clock;
                const bdem::core::SpectralStep spectral = sim.spectralTimeStep(200, 1e-4);
                std::printf("  spectral (%s start) %.4g s = %.2f times the bound, %d iterations over %zu springs, %.1f steps\n",
                            start, spectral.criticalStep, spectral.criticalStep / bound, spectral.iterations, spectral.contacts,
                            clock.seconds() / stepSeconds);
            }
            settings.stepLimit = bdem::core::StepLimit::Spectral;
            sim.setSettings(settings);
            bdem::Stopwatch limitClock;
            const double limit = sim.limitingTimeStep();
            const double limitSteps = limitClock.seconds() / stepSeconds;
            std::printf("  spectral limit with its margins %.4g s = %.2f times the bound, %.1f steps per rebuild; the runs "
                        "so far rebuilt every %.0f steps, so it would cost %.2f %% of them\n",
                        limit, limit / bound, limitSteps, stepsPerRebuild, 100.0 * limitSteps / stepsPerRebuild);
        }
    } catch (const bdem::Error& e) {
        std::cerr << "benchStepLimit: " << e.what() << '\n';
        return 1;
    }
    return 0;
}
