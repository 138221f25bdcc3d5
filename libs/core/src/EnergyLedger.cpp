// The energy ledger: kinetic, potential and strain energy now, and what was exchanged on the way
// (friction, damping, dashpots, bond breaks, boundary work), summed in a fixed order.
#include "Geometry.h"
#include "bdem/core/ContactForces.h"
#include "bdem/core/Simulation.h"

#include <cmath>

namespace bdem::core {

namespace {
/// Serial sum of f(k) for k in [0, n) in index order, so the rounding never depends on the threads.
template <class F>
double orderedSum(std::size_t n, F&& f) {
    double total = 0;
    for (std::size_t k = 0; k < n; ++k) total += f(k);
    return total;
}
double orderedSum(const std::vector<double>& values) {
    return orderedSum(values.size(), [&](std::size_t k) { return values[k]; });
}
} // namespace

EnergyLedger Simulation::energy() const {
    EnergyLedger e;
    const std::size_t n = st_.radius.size();
    const std::size_t materialCount = st_.materials.size();
    const Vec3 g = st_.settings.gravity;
    const bool shadow = st_.settings.trackEnergy && st_.previousVelocity.size() == n && st_.steps > 0 && st_.previousKeptAt == st_.steps;
    // positions at the last force evaluation (see the note on st_.previousVelocity)
    std::vector<Vec3> x(n);
    for (std::size_t s = 0; s < n; ++s) {
        const int c = st_.clump[s];
        if (!shadow) x[s] = st_.position[s];
        else if (c < 0) x[s] = st_.position[s] - st_.timeStep * st_.velocity[s];
        else x[s] = st_.clumpPreviousPosition[c] + st_.clumpPreviousOrientation[c] * st_.memberOffset[s];
    }
    for (std::size_t s = 0; s < n; ++s) {
        if (st_.clump[s] >= 0) continue;
        e.kinetic += freeKineticEnergyOfSphere(static_cast<int>(s));
        for (int k = 0; k < 3; ++k)
            if (!(st_.dofs[s] & (1u << k))) e.gravityPotential -= st_.mass[s] * g[k] * x[s][k];
    }
    for (std::size_t c = 0; c < st_.clumpMass.size(); ++c) {
        e.kinetic += freeKineticEnergyOfClump(static_cast<int>(c));
        const Vec3 centre = shadow ? st_.clumpPreviousPosition[c] : st_.clumpPosition[c];
        for (int k = 0; k < 3; ++k)
            if (!(st_.clumpDofs[c] & (1u << k))) e.gravityPotential -= st_.clumpMass[c] * g[k] * centre[k];
    }
    if (!st_.pairStart.empty()) {
        for (std::size_t i = 0; i < n; ++i) {
            for (int p = st_.pairStart[i]; p < st_.pairStart[i + 1]; ++p) {
                const std::size_t j = static_cast<std::size_t>(st_.pairJ[p]);
                const ContactLaw& law = pairLaw_[static_cast<std::size_t>(st_.material[i]) * materialCount + st_.material[j]];
                const double overlap = st_.radius[i] + st_.radius[j] - pairSeparation(p, x[i], x[j]).norm();
                const double strain =
                    contact::normalSpringEnergy(law.kn, overlap) + contact::shearSpringEnergy(st_.pairShear[p], law.ks);
                if (st_.pairBond[p] >= 0) {
                    e.bondStrain += strain;
                } else if (overlap > 0) {
                    e.contactStrain += strain;
                }
            }
            for (int k = st_.wallStart[i]; k < st_.wallStart[i + 1]; ++k) {
                const Wall& wall = st_.walls[st_.wallContactWall[k]];
                const ContactLaw& law =
                    wallLaw_[static_cast<std::size_t>(st_.wallContactWall[k]) * materialCount + st_.material[i]];
                // the wall stood lastMove back at the force evaluation: shift the sphere forward instead
                const Vec3 back = shadow ? wall.lastMove : Vec3::Zero();
                const Vec3 xWall = wallSidePosition(i, x[i] + back);
                const double overlap = st_.radius[i] - detail::wallContactGeometry(wall, st_.wallContactFacet[k], xWall).distance;
                if (overlap > 0 && (wall.kind != WallKind::Mesh || meshRowShadow(i, k, xWall) < 0))
                    e.contactStrain += contact::normalSpringEnergy(law.kn, overlap) +
                                       contact::shearSpringEnergy(st_.wallContactShear[k], law.ks);
            }
        }
    }
    for (std::size_t k = 0; k < st_.mirrorI.size(); ++k) {
        const std::size_t i = static_cast<std::size_t>(st_.mirrorI[k]), j = static_cast<std::size_t>(st_.mirrorJ[k]);
        const MirrorImage image(st_.settings, st_.mirrorImage[k]);
        const ContactLaw& law = pairLaw_[static_cast<std::size_t>(st_.material[i]) * materialCount + st_.material[j]];
        const double overlap = st_.radius[i] + st_.radius[j] - nearestImage(image.point(x[j]) - x[i]).norm();
        // a sphere and its own image share one contact, of which the model holds half
        if (overlap > 0)
            e.contactStrain += (i == j ? 0.5 : 1.0) * (contact::normalSpringEnergy(law.kn, overlap) +
                                                       contact::shearSpringEnergy(st_.mirrorShear[k], law.ks));
    }
    e.frictionDissipated = orderedSum(st_.accFriction);
    e.dashpotDissipated = orderedSum(st_.accDashpot);
    e.bondBreakReleased = orderedSum(st_.accBondBreak);
    e.dampingDissipated = orderedSum(st_.accDamping) +
                          orderedSum(st_.clumpDampingAcc.size(), [&](std::size_t c) { return st_.clumpDampingAcc[c]; });
    // The last step booked an external load's work over (x_{n+1} - x_{n-1}) / 2; the ledger stands at x_n,
    // so the half beyond it is taken back (as the walls are shifted back above).
    const auto clumpWork = [&](std::size_t c) {
        double work = st_.clumpWorkAcc[c];
        if (shadow) {
            Vec3 load = st_.clumpExternalForce[c];
            for (int k = 0; k < 3; ++k)
                if (st_.clumpDofs[c] & (1u << k)) load[k] = 0;
            const Vec3 torque = (st_.clumpDofs[c] & FixRotation) ? Vec3::Zero() : st_.clumpExternalTorque[c];
            work -= 0.5 * st_.timeStep * (load.dot(st_.clumpVelocity[c]) + torque.dot(st_.clumpSpin[c]));
        }
        return work;
    };
    e.boundaryWork = st_.boundaryWork + orderedSum(st_.clumpWorkAcc.size(), clumpWork) +
                     orderedSum(st_.accBoundary);
    e.initialTotal = st_.initialEnergy;
    return e;
}

} // namespace bdem::core
