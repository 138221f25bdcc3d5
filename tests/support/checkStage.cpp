// checkStage STAGE_DIR [--min-spheres N]: reads a stage's state files with the VTK readers, loads them
// into the engine (which checks that the tables agree) and checks that every number is finite.
// Prints "spheres N bonds M clumps C walls W" and exits 0, or explains the problem and exits 1.
// checkStage STAGE_DIR --print-weight: prints the weight of everything in the state [N].
// checkStage STAGE_DIR --print-scene: prints "periodicAxis A period L stepLimit S walls W crossing P", where P
// counts the touching pairs whose spheres lie on the two sides of a periodic boundary, then
// " mirrorPlanes M mirrorContacts K cutClumps C minX X minY Y0 maxY Y1": the mirror planes, the touching pairs with an
// image, the clumps a plane cuts, the least sphere x (a half model has nothing below its plane) and the
// least and largest sphere y.
#include "bdem/base/Error.h"
#include "bdem/caseio/StateFile.h"
#include "bdem/core/Simulation.h"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <iostream>
#include <string>

int main(int argc, char** argv) {
    if (argc < 2) {
        std::cerr << "usage: checkStage STAGE_DIR [--min-spheres N]\n";
        return 1;
    }
    const std::size_t minSpheres = argc >= 4 && std::string(argv[2]) == "--min-spheres" ? std::stoul(argv[3]) : 0;
    try {
        const bdem::core::State state = bdem::caseio::readState(argv[1]);
        bdem::core::Simulation sim;
        sim.loadState(state);
        if (argc >= 3 && std::string(argv[2]) == "--print-weight") {
            double mass = 0;
            for (std::size_t k = 0; k < state.radius.size(); ++k)
                if (state.clump[k] < 0) mass += state.mass[k];
            for (double m : state.clumpMass) mass += m;
            std::cout.precision(17);
            std::cout << mass * state.settings.gravity.norm() << "\n";
            return 0;
        }
        if (argc >= 3 && std::string(argv[2]) == "--print-scene") {
            const bdem::core::Settings& g = state.settings;
            std::size_t crossing = 0;
            if (state.prepared && g.periodic())
                for (std::size_t i = 0; i < state.radius.size(); ++i)
                    for (int p = state.pairStart[i]; p < state.pairStart[i + 1]; ++p) {
                        const int j = state.pairJ[p];
                        if (state.pairTouching[p] &&
                            std::abs(g.wrapped(state.position[i])[g.periodicAxis] - g.wrapped(state.position[j])[g.periodicAxis]) >
                                0.5 * g.periodicLength)
                            ++crossing;
                    }
            std::cout << "periodicAxis " << g.periodicAxis << " period " << g.periodicLength << " stepLimit "
                      << (g.stepLimit == bdem::core::StepLimit::Spectral ? "spectral" : "bound") << " walls "
                      << state.walls.size() << " crossing " << crossing;
            std::size_t mirrorContacts = 0, cutClumps = 0;
            for (std::int32_t t : state.mirrorTouching) mirrorContacts += t != 0;
            for (std::uint8_t c : state.clumpMirrorCut) cutClumps += c != 0;
            double minX = INFINITY, minY = INFINITY, maxY = -INFINITY;
            for (const auto& x : state.position) {
                minX = std::min(minX, x.x());
                minY = std::min(minY, x.y());
                maxY = std::max(maxY, x.y());
            }
            std::cout << " mirrorPlanes " << g.mirrorPlanes << " mirrorContacts " << mirrorContacts << " cutClumps " << cutClumps
                      << " minX " << minX << " minY " << minY << " maxY " << maxY << "\n";
            return 0;
        }
        for (std::size_t k = 0; k < state.radius.size(); ++k)
            if (!state.position[k].allFinite() || !state.velocity[k].allFinite() || !std::isfinite(state.radius[k])) {
                std::cerr << argv[1] << ": sphere " << k << " has a non-finite value\n";
                return 1;
            }
        if (state.radius.size() < minSpheres) {
            std::cerr << argv[1] << ": " << state.radius.size() << " spheres, expected at least " << minSpheres << "\n";
            return 1;
        }
        const unsigned blocks = bdem::caseio::stateIndexBlocks(argv[1]);
        if (blocks != 6) {
            std::cerr << argv[1] << ": state.vtm opens " << blocks << " blocks, expected 6\n";
            return 1;
        }
        std::cout << "spheres " << state.radius.size() << " bonds " << state.bonds.size() << " clumps "
                  << state.clumpMass.size() << " walls " << state.walls.size() << "\n";
        return 0;
    } catch (const std::exception& e) {
        std::cerr << argv[1] << ": " << e.what() << "\n";
        return 1;
    }
}
