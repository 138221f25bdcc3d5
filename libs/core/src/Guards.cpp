// The guards that stop a run going bad (non-finite state, runaway overlap, bodies leaving the domain,
// energy growth) with the step, the bodies and the likely cause.
#include "bdem/base/Error.h"
#include "bdem/core/Simulation.h"

#include <algorithm>
#include <cmath>
#include <sstream>

namespace bdem::core {

void Simulation::failWithDiagnostic(const std::string& cause, const std::vector<int>& spheres) const {
    std::ostringstream out;
    out << "the run was stopped at step " << st_.steps << " (t = " << st_.time << " s, dt = " << st_.timeStep << " s): " << cause;
    int shown = 0;
    for (int s : spheres) {
        if (s < 0 || shown++ >= 6) continue;
        out << "\n  sphere " << s;
        if (st_.clump[s] >= 0) out << " (clump " << st_.clump[s] << ")";
        out << " at (" << st_.position[s].x() << ", " << st_.position[s].y() << ", " << st_.position[s].z() << ") m, velocity ("
            << st_.velocity[s].x() << ", " << st_.velocity[s].y() << ", " << st_.velocity[s].z() << ") m/s, radius " << st_.radius[s] << " m";
    }
    throw NumericalError(out.str());
}

void Simulation::checkGuardsAfterStep() {
    const OverlapAlarm* worst = nullptr;
    for (const OverlapAlarm& alarm : alarms_)
        if (alarm.i >= 0 && (!worst || alarm.ratio > worst->ratio)) worst = &alarm;
    if (worst) {
        std::ostringstream cause;
        cause << "runaway overlap: " << worst->ratio << " of the smaller radius (limit "
              << st_.settings.maxOverlapRatio << ") between sphere " << worst->i << " and "
              << (worst->j >= 0 ? "sphere " + std::to_string(worst->j)
                                : "wall '" + st_.walls[-(worst->j + 1)].name + "'")
              << ". Likely cause: a time step above the critical one for these stiffnesses, bodies created "
                 "overlapping, or a load too large for the contact stiffness.";
        failWithDiagnostic(cause.str(), {worst->i, worst->j});
    }
    if (bodiesInvalid_) {
        std::vector<int> culprits;
        const auto [domainMin, domainMax] = guardBox();
        for (std::size_t s = 0; s < st_.radius.size(); ++s) {
            const bool bad = !(st_.position[s].allFinite() && st_.velocity[s].allFinite()) ||
                             (st_.position[s].array() < domainMin.array()).any() ||
                             (st_.position[s].array() > domainMax.array()).any();
            if (bad) culprits.push_back(static_cast<int>(s));
        }
        const bool nonFinite = std::any_of(culprits.begin(), culprits.end(), [&](int s) {
            return !(st_.position[s].allFinite() && st_.velocity[s].allFinite());
        });
        failWithDiagnostic(
            std::to_string(culprits.size()) + (nonFinite ? " bodies have a non-finite (NaN or infinite) state. "
                                                           "Likely cause: a time step above the critical one."
                                                         : " bodies left the domain. Likely cause: a missing "
                                                           "or too soft wall, or an unstable run."),
            culprits);
    }
}

std::pair<Vec3, Vec3> Simulation::guardBox() const {
    Vec3 lo = st_.settings.domainMin, hi = st_.settings.domainMax;
    if (st_.settings.periodic()) {
        lo[st_.settings.periodicAxis] = -INFINITY;
        hi[st_.settings.periodicAxis] = INFINITY;
    }
    return {lo, hi};
}

void Simulation::checkEnergyGuard() {
    const EnergyLedger e = energy();
    const double scale = std::abs(e.kinetic) + std::abs(e.contactStrain) + std::abs(e.bondStrain) +
                         std::abs(e.boundaryWork) + e.frictionDissipated + e.dampingDissipated +
                         e.dashpotDissipated + e.bondBreakReleased;
    st_.energyScale = std::max(st_.energyScale, scale);
    const double residual = std::abs(e.residual());
    if (st_.energyScale > 0 && residual > st_.settings.maxEnergyResidualRatio * st_.energyScale) {
        std::ostringstream cause;
        cause << "energy balance broken: residual " << residual << " J against an energy scale of "
              << st_.energyScale << " J (limit " << st_.settings.maxEnergyResidualRatio
              << " of it). Likely cause: a time step above the critical one (critical estimate "
              << const_cast<Simulation*>(this)->criticalTimeStep() << " s).";
        // the fastest sphere is the most likely place to look
        int fastest = -1;
        double vmax = -1;
        for (std::size_t s = 0; s < st_.radius.size(); ++s)
            if (st_.velocity[s].squaredNorm() > vmax) {
                vmax = st_.velocity[s].squaredNorm();
                fastest = static_cast<int>(s);
            }
        failWithDiagnostic(cause.str(), {fastest});
    }
}

} // namespace bdem::core
