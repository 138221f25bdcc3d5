// checkSleeper placed STAGE DENSITY: the sleeper clump's mass is DENSITY times the volume of the solid
//   recorded in the stage, its principal inertia is the solid's (both halved for each mirror plane that
//   cuts the sleeper: the clump is that part of the whole body), and no ballast sphere overlaps a sleeper
//   sphere by more than 5 % of the smaller radius; with REST_SPEED, no sphere of the sleeper moves that fast.
// checkSleeper voided STAGE: no ballast sphere reaches into a void region recorded in the stage, and the
//   sleeper's base has no ballast contact over the voids' lengths (less one sleeper-sphere radius at
//   each edge, where a contact point next to the void can lie).
// Prints what it measured; exits 0 when every check holds, 1 otherwise.
#include "bdem/ballast/SleeperPlacement.h"
#include "bdem/caseio/StateFile.h"
#include "bdem/core/MassProperties.h"
#include "bdem/core/State.h"

#include <cmath>
#include <cstdio>
#include <iostream>
#include <string>

using namespace bdem;

namespace {

int checkPlaced(const core::State& state, const ballast::SleeperRecord& sleeper, double density, double restSpeed) {
    int failures = 0;
    // every member sphere's centre moves at v + w x r; the fastest is the sleeper's speed
    const int c = sleeper.clump;
    double fastest = 0;
    for (std::size_t k = 0; k < state.radius.size(); ++k)
        if (state.clump[k] == c)
            fastest = std::max(fastest, (state.clumpVelocity[c] + state.clumpSpin[c].cross(state.position[k] - state.clumpPosition[c])).norm());
    std::printf("sleeper's fastest sphere moves at %.3g m/s\n", fastest);
    if (restSpeed > 0 && !(fastest < restSpeed)) {
        std::printf("FAIL: the sleeper is not at rest (below %.3g m/s)\n", restSpeed);
        ++failures;
    }
    const geometry::Solid solid = sleeper.solid(state);
    const double mass = state.clumpMass[sleeper.clump];
    double share = 1;
    for (unsigned cut = state.clumpMirrorCut[sleeper.clump]; cut != 0; cut &= cut - 1) share *= 0.5;
    std::printf("sleeper cut by %d mirror planes: the clump is %.4g of the whole body\n",
                static_cast<int>(std::round(-std::log2(share))), share);
    const double expected = share * density * solid.moments().volume;
    std::printf("sleeper mass %.6g kg, density x solid volume %.6g kg\n", mass, expected);
    if (std::abs(mass - expected) > 1e-9 * expected) {
        std::printf("FAIL: the clump's mass is not the solid's\n");
        ++failures;
    }
    const core::Vec3 moments = core::principalAxes(share * density * solid.moments().inertia).moments;
    const core::Vec3 clump = state.clumpInertia[sleeper.clump];
    for (int k = 0; k < 3; ++k) {
        std::printf("principal inertia %d: clump %.6g, solid %.6g kg m^2\n", k, clump[k], moments[k]);
        if (std::abs(clump[k] - moments[k]) > 1e-6 * moments.maxCoeff()) {
            std::printf("FAIL: the clump's inertia is not the solid's\n");
            ++failures;
        }
    }
    double worst = 0;
    for (std::size_t i = 0; i < state.radius.size(); ++i) {
        if (state.clump[i] != sleeper.clump) continue;
        for (std::size_t j = 0; j < state.radius.size(); ++j) {
            if (state.clump[j] == sleeper.clump) continue;
            const double gap = (state.position[i] - state.position[j]).norm() - state.radius[i] - state.radius[j];
            worst = std::max(worst, -gap / std::min(state.radius[i], state.radius[j]));
        }
    }
    std::printf("largest ballast-sleeper overlap %.4f of the smaller radius (allowed 0.05)\n", worst);
    if (worst > 0.05) {
        std::printf("FAIL: a ballast sphere overlaps the sleeper\n");
        ++failures;
    }
    return failures;
}

int checkVoided(const core::State& state, const ballast::SleeperRecord& sleeper, const std::vector<double>& bounds) {
    int failures = 0;
    core::Simulation sim;
    sim.loadState(state);
    const auto contacts = ballast::sleeperContacts(sim, sleeper);
    for (std::size_t r = 0; r + 5 < bounds.size(); r += 6) {
        const core::Vec3 lo(bounds[r], bounds[r + 1], bounds[r + 2]), hi(bounds[r + 3], bounds[r + 4], bounds[r + 5]);
        const geometry::Solid box = geometry::boxSolid(lo, hi, "void");
        std::size_t inside = 0, touching = 0;
        for (std::size_t k = 0; k < state.radius.size(); ++k)
            if (state.clump[k] < 0 && ballast::sphereTouchesSolid(box, state.position[k], state.radius[k])) ++inside;
        for (const auto& c : contacts)
            if (c.face == ballast::SleeperFace::Base && c.point.x() > lo.x() + sleeper.sphereRadius &&
                c.point.x() < hi.x() - sleeper.sphereRadius)
                ++touching;
        std::printf("void x %.4g to %.4g m: %zu ballast spheres reach into it, %zu base contacts over it\n", lo.x(),
                    hi.x(), inside, touching);
        if (inside > 0 || touching > 0) {
            std::printf("FAIL: the void is not empty or the sleeper is supported over it\n");
            ++failures;
        }
    }
    return failures;
}

} // namespace

int main(int argc, char** argv) {
    if (argc < 3) {
        std::cerr << "usage: checkSleeper placed STAGE DENSITY [REST_SPEED] | voided STAGE\n";
        return 1;
    }
    try {
        caseio::StateExtras extras;
        const core::State state = caseio::readState(argv[2], &extras);
        const ballast::SleeperRecord sleeper = ballast::loadSleeper(extras.numbers, argv[2]);
        const std::string mode = argv[1];
        int failures = 0;
        if (mode == "placed" && argc >= 4) failures = checkPlaced(state, sleeper, std::stod(argv[3]), argc >= 5 ? std::stod(argv[4]) : 0.0);
        else if (mode == "voided") failures = checkVoided(state, sleeper, extras.numbers["voidBounds"]);
        else {
            std::cerr << "unknown mode " << mode << "\n";
            return 1;
        }
        return failures == 0 ? 0 : 1;
    } catch (const std::exception& e) {
        std::cerr << argv[2] << ": " << e.what() << "\n";
        return 1;
    }
}
