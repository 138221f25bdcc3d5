// Critical time step, energy ledger, force balance and the guards that stop a run going bad.
#include "Geometry.h"
#include "bdem/base/Error.h"
#include "bdem/core/Simulation.h"

#include <algorithm>
#include <map>
#include <cmath>
#include <sstream>

namespace bdem::core {

namespace {
/// Serial sum of f(k) for k in [0, n) in index order, so the rounding never depends on the threads.
template <class F>
double orderedSum(std::size_t n, F&& f) {
    double total = 0;
    for (std::size_t k = 0; k < n; ++k) total += f(k);
    return total;
}
} // namespace

double Simulation::largestFreeBound(const std::vector<double>& sphereSum, const std::vector<double>& clumpSum) const {
    // a body with every degree of freedom prescribed has no mode of its own to go unstable
    double largest = 0;
    for (std::size_t s = 0; s < sphereSum.size(); ++s)
        if (clumpOf_[s] < 0 && dofs_[s] != FixAll) largest = std::max(largest, sphereSum[s]);
    for (std::size_t c = 0; c < clumpSum.size(); ++c)
        if (clumpDofs_[c] != FixAll) largest = std::max(largest, clumpSum[c]);
    return largest;
}

double Simulation::criticalTimeStep() {
    ensureReady();
    std::vector<double> sphereSum, clumpSum;
    bodyEigenBounds(sphereSum, clumpSum);
    const double largest = largestFreeBound(sphereSum, clumpSum);
    return largest > 0 ? 2.0 / std::sqrt(largest) : INFINITY;
}

double Simulation::scaleInertiaForStep(double factor) {
    if (!(factor >= 1.0)) throw InputError("density scaling: the step factor must be at least 1, got " + formatNumber(factor));
    ensureReady();
    removeInertiaScaling();
    std::vector<double> sphereSum, clumpSum;
    bodyEigenBounds(sphereSum, clumpSum);
    const double largest = largestFreeBound(sphereSum, clumpSum);
    if (!(largest > 0) || factor == 1.0) return 1.0;
    const double target = largest / (factor * factor);
    sphereScale_.assign(sphereSum.size(), 1.0);
    clumpScale_.assign(clumpSum.size(), 1.0);
    double most = 1.0;
    for (std::size_t s = 0; s < sphereSum.size(); ++s) {
        if (clumpOf_[s] >= 0 || dofs_[s] == FixAll || sphereSum[s] <= target) continue;
        sphereScale_[s] = sphereSum[s] / target;
        invMass_[s] /= sphereScale_[s];
        invInertia_[s] /= sphereScale_[s];
        most = std::max(most, sphereScale_[s]);
    }
    for (std::size_t c = 0; c < clumpSum.size(); ++c) {
        if (clumpDofs_[c] == FixAll || clumpSum[c] <= target) continue;
        clumpScale_[c] = clumpSum[c] / target;
        clumpAngMom_[c] *= clumpScale_[c]; // the same spin
        most = std::max(most, clumpScale_[c]);
    }
    if (autoSafety_ > 0) refreshTimeStep();
    return most;
}

void Simulation::removeInertiaScaling() {
    if (sphereScale_.empty()) return;
    for (std::size_t s = 0; s < sphereScale_.size(); ++s) {
        invMass_[s] *= sphereScale_[s];
        invInertia_[s] *= sphereScale_[s];
    }
    for (std::size_t c = 0; c < clumpScale_.size(); ++c) clumpAngMom_[c] /= clumpScale_[c];
    sphereScale_.clear();
    clumpScale_.clear();
    if (autoSafety_ > 0) refreshTimeStep();
}

void Simulation::bodyEigenBounds(std::vector<double>& sphereSum, std::vector<double>& clumpSum) const {
    // Bound on the largest eigenvalue of M^-1/2 K M^-1/2: for each contact c, lambda_c bounds the
    // contact's own block; by Cauchy-Schwarz the system's largest eigenvalue is at most the largest
    // over bodies of the sum of lambda_c over that body's contacts. For spheres the normal and the two
    // shear-rotation modes of a contact are orthogonal, so lambda_c is their maximum (exact for one
    // contact); a clump's arms are not along the normal, so its contacts use the trace, which is larger.
    // Central difference is stable for omega dt < 2.
    const std::size_t n = radius_.size();
    const std::size_t clumps = clumpMass_.size();
    const std::size_t materialCount = materials_.size();
    sphereSum.assign(n, 0.0);
    clumpSum.assign(clumps, 0.0);

    struct Side {
        double invMass = 0, rotational = 0; // rotational: arm^2 / I for the shear mode
        double normalRotational = 0;        // |arm x n|^2 / I, clumps only
        bool clump = false;
    };
    auto side = [&](std::size_t s, const Vec3& contactPoint, const Vec3& nrm, double arm) {
        Side out;
        const int c = clumpOf_[s];
        if (c < 0) {
            const bool fixedTranslation = (dofs_[s] & FixTranslation) == FixTranslation;
            out.invMass = fixedTranslation ? 0.0 : invMass_[s];
            out.rotational = (dofs_[s] & FixRotation) ? 0.0 : arm * arm * invInertia_[s];
            return out;
        }
        out.clump = true;
        const Vec3 r = contactPoint - clumpPos_[c];
        const double scale = clumpScale(static_cast<std::size_t>(c));
        const double invI = (clumpDofs_[c] & FixRotation) ? 0.0 : 1.0 / (scale * clumpInertia_[c].minCoeff());
        out.invMass = (clumpDofs_[c] & FixTranslation) == FixTranslation ? 0.0 : 1.0 / (scale * clumpMass_[c]);
        out.rotational = (r.squaredNorm() + r.dot(nrm) * r.dot(nrm)) * invI;
        out.normalRotational = r.cross(nrm).squaredNorm() * invI;
        return out;
    };
    auto lambda = [](const ContactLaw& law, const Side& a, const Side& b) {
        const double normal = law.kn * (a.invMass + b.invMass + a.normalRotational + b.normalRotational);
        const double shear = law.ks * (a.invMass + b.invMass + a.rotational + b.rotational);
        if (a.clump || b.clump) return normal + law.ks * (a.invMass + b.invMass) + shear; // trace bound
        return std::max(normal, shear);
    };
    auto addTo = [&](std::size_t s, double value) {
        if (clumpOf_[s] >= 0) clumpSum[clumpOf_[s]] += value;
        else sphereSum[s] += value;
    };
    for (std::size_t i = 0; i < n; ++i) {
        for (int p = pairStart_[i]; p < pairStart_[i + 1]; ++p) {
            const std::size_t j = static_cast<std::size_t>(pairJ_[p]);
            const Vec3 d = pos_[j] - pos_[i];
            const double dist = d.norm();
            const Vec3 nrm = dist > 0 ? Vec3(d / dist) : Vec3::UnitZ();
            const double overlap = std::max(0.0, radius_[i] + radius_[j] - dist);
            const double ai = radius_[i] - 0.5 * overlap, aj = radius_[j] - 0.5 * overlap;
            const Vec3 point = pos_[i] + ai * nrm;
            const ContactLaw& law = pairLaw_[static_cast<std::size_t>(material_[i]) * materialCount + material_[j]];
            const double value = lambda(law, side(i, point, nrm, ai), side(j, point, -nrm, aj));
            addTo(i, value);
            addTo(j, value);
        }
        for (int k = wallStart_[i]; k < wallStart_[i + 1]; ++k) {
            const ContactLaw& law =
                wallLaw_[static_cast<std::size_t>(wallContacts_[k].wall) * materialCount + material_[i]];
            const Wall& wall = walls_[wallContacts_[k].wall];
            const Vec3 nrm = wall.kind == WallKind::Plane ? Vec3(-wall.normal) : Vec3::UnitZ();
            const Vec3 point = pos_[i] + radius_[i] * nrm;
            addTo(i, lambda(law, side(i, point, nrm, radius_[i]), Side{}));
        }
    }
}

EnergyLedger Simulation::energy() const {
    EnergyLedger e;
    const std::size_t n = radius_.size();
    const std::size_t materialCount = materials_.size();
    const Vec3 g = settings_.gravity;
    const bool shadow = settings_.trackEnergy && velPrev_.size() == n && steps_ > 0 && previousKeptAt_ == steps_;
    // positions at the last force evaluation (see the note on velPrev_)
    std::vector<Vec3> x(n);
    for (std::size_t s = 0; s < n; ++s) {
        const int c = clumpOf_[s];
        if (!shadow) x[s] = pos_[s];
        else if (c < 0) x[s] = pos_[s] - dt_ * vel_[s];
        else x[s] = clumpPosPrev_[c] + clumpQuatPrev_[c] * memberOffset_[s];
    }
    for (std::size_t s = 0; s < n; ++s) {
        if (clumpOf_[s] >= 0) continue;
        e.kinetic += freeKineticEnergyOfSphere(static_cast<int>(s));
        for (int k = 0; k < 3; ++k)
            if (!(dofs_[s] & (1u << k))) e.gravityPotential -= sphereMass_[s] * g[k] * x[s][k];
    }
    for (std::size_t c = 0; c < clumpMass_.size(); ++c) {
        e.kinetic += freeKineticEnergyOfClump(static_cast<int>(c));
        const Vec3 centre = shadow ? clumpPosPrev_[c] : clumpPos_[c];
        for (int k = 0; k < 3; ++k)
            if (!(clumpDofs_[c] & (1u << k))) e.gravityPotential -= clumpMass_[c] * g[k] * centre[k];
    }
    if (!pairStart_.empty()) {
        for (std::size_t i = 0; i < n; ++i) {
            for (int p = pairStart_[i]; p < pairStart_[i + 1]; ++p) {
                const std::size_t j = static_cast<std::size_t>(pairJ_[p]);
                const ContactLaw& law = pairLaw_[static_cast<std::size_t>(material_[i]) * materialCount + material_[j]];
                const double overlap = radius_[i] + radius_[j] - (x[j] - x[i]).norm();
                const double shearPart = law.ks > 0 ? 0.5 * pairHist_[p].shear.squaredNorm() / law.ks : 0.0;
                if (pairHist_[p].bond >= 0) {
                    e.bondStrain += 0.5 * law.kn * overlap * overlap + shearPart;
                } else if (overlap > 0) {
                    e.contactStrain += 0.5 * law.kn * overlap * overlap + shearPart;
                }
            }
            for (int k = wallStart_[i]; k < wallStart_[i + 1]; ++k) {
                const WallContact& contact = wallContacts_[k];
                const Wall& wall = walls_[contact.wall];
                const ContactLaw& law = wallLaw_[static_cast<std::size_t>(contact.wall) * materialCount + material_[i]];
                // the wall stood lastMove back at the force evaluation: shift the sphere forward instead
                const Vec3 back = shadow ? wall.lastMove : Vec3::Zero();
                const double overlap = radius_[i] - detail::wallContactGeometry(wall, contact.facet, x[i] + back).distance;
                if (overlap > 0)
                    e.contactStrain += 0.5 * law.kn * overlap * overlap +
                                       (law.ks > 0 ? 0.5 * contact.shear.squaredNorm() / law.ks : 0.0);
            }
        }
    }
    e.frictionDissipated = orderedSum(energyAcc_.size(), [&](std::size_t s) { return energyAcc_[s].friction; });
    e.dashpotDissipated = orderedSum(energyAcc_.size(), [&](std::size_t s) { return energyAcc_[s].dashpot; });
    e.bondBreakReleased = orderedSum(energyAcc_.size(), [&](std::size_t s) { return energyAcc_[s].bondBreak; });
    e.dampingDissipated = orderedSum(energyAcc_.size(), [&](std::size_t s) { return energyAcc_[s].damping; }) +
                          orderedSum(clumpDampingAcc_.size(), [&](std::size_t c) { return clumpDampingAcc_[c]; });
    // The last step booked an external load's work over (x_{n+1} - x_{n-1}) / 2; the ledger stands at x_n,
    // so the half beyond it is taken back (as the walls are shifted back above).
    const auto clumpWork = [&](std::size_t c) {
        double work = clumpWorkAcc_[c];
        if (shadow) {
            Vec3 load = clumpExtForce_[c];
            for (int k = 0; k < 3; ++k)
                if (clumpDofs_[c] & (1u << k)) load[k] = 0;
            const Vec3 torque = (clumpDofs_[c] & FixRotation) ? Vec3::Zero() : clumpExtTorque_[c];
            work -= 0.5 * dt_ * (load.dot(clumpVel_[c]) + torque.dot(clumpOmega_[c]));
        }
        return work;
    };
    e.boundaryWork = boundaryWork_ + orderedSum(clumpWorkAcc_.size(), clumpWork) +
                     orderedSum(energyAcc_.size(), [&](std::size_t s) { return energyAcc_[s].boundary; });
    e.initialTotal = initialEnergy_;
    return e;
}

double Simulation::unbalancedForceRatio() const {
    const Vec3 g = settings_.gravity;
    double unbalanced = 0;
    std::size_t bodies = 0;
    for (std::size_t s = 0; s < radius_.size(); ++s) {
        if (clumpOf_[s] >= 0 || dofs_[s] == FixAll) continue;
        unbalanced += (force_[s] + sphereMass_[s] * g).norm();
        ++bodies;
    }
    for (std::size_t c = 0; c < clumpMass_.size(); ++c) {
        if (clumpDofs_[c] == FixAll) continue;
        unbalanced += (clumpForce_[c] + clumpMass_[c] * g + clumpExtForce_[c]).norm();
        ++bodies;
    }
    const ContactStatistics stats = contactStatistics();
    if (bodies == 0) return 0.0;
    if (stats.meanForce <= 0) return INFINITY;
    return unbalanced / static_cast<double>(bodies) / stats.meanForce;
}

double Simulation::particleUnbalancedForceRatio() const {
    const Vec3 g = settings_.gravity;
    // net force per particle: spheres of one group (a bonded cluster) together, others alone
    std::map<int, Vec3> groupForce;
    double unbalanced = 0;
    std::size_t bodies = 0;
    for (std::size_t s = 0; s < radius_.size(); ++s) {
        if (clumpOf_[s] >= 0 || dofs_[s] == FixAll) continue;
        const Vec3 net = force_[s] + sphereMass_[s] * g;
        if (group_[s] >= 0) {
            auto [it, added] = groupForce.try_emplace(group_[s], Vec3::Zero());
            it->second += net;
        } else {
            unbalanced += net.norm();
            ++bodies;
        }
    }
    for (const auto& [group, net] : groupForce) unbalanced += net.norm();
    bodies += groupForce.size();
    for (std::size_t c = 0; c < clumpMass_.size(); ++c) {
        if (clumpDofs_[c] == FixAll) continue;
        unbalanced += (clumpForce_[c] + clumpMass_[c] * g + clumpExtForce_[c]).norm();
        ++bodies;
    }
    // mean force of contacts between particles (bonds and contacts inside one group excluded), and only
    // where a free body takes part: the forces among held bodies say nothing about the moving ones
    auto held = [&](std::size_t s) {
        return clumpOf_[s] >= 0 ? clumpDofs_[clumpOf_[s]] == FixAll : dofs_[s] == FixAll;
    };
    double total = 0;
    std::size_t count = 0;
    if (!pairStart_.empty())
        for (std::size_t i = 0; i < radius_.size(); ++i)
            for (int p = pairStart_[i]; p < pairStart_[i + 1]; ++p) {
                const int j = pairJ_[p];
                if (pairHist_[p].bond >= 0 || (group_[i] >= 0 && group_[i] == group_[j])) continue;
                if (held(i) && held(static_cast<std::size_t>(j))) continue;
                const double f = pairForce_[p].norm();
                if (f <= 0) continue;
                total += f;
                ++count;
            }
    for (std::size_t s = 0; s + 1 < wallStart_.size(); ++s) {
        if (held(s)) continue;
        for (int k = wallStart_[s]; k < wallStart_[s + 1]; ++k) {
            const double f = wallContacts_[k].force.norm();
            if (f <= 0) continue;
            total += f;
            ++count;
        }
    }
    if (bodies == 0) return 0.0;
    if (count == 0) return INFINITY;
    return unbalanced / static_cast<double>(bodies) / (total / static_cast<double>(count));
}

ContactStatistics Simulation::contactStatistics() const {
    ContactStatistics stats;
    double total = 0;
    for (std::size_t p = 0; p < pairForce_.size(); ++p) {
        const double f = pairForce_[p].norm();
        if (f <= 0) continue;
        ++stats.sphereContacts;
        total += f;
        stats.maxForce = std::max(stats.maxForce, f);
    }
    for (const WallContact& contact : wallContacts_) {
        const double f = contact.force.norm();
        if (f <= 0) continue;
        ++stats.wallContacts;
        total += f;
        stats.maxForce = std::max(stats.maxForce, f);
    }
    for (const Bond& bond : bonds_) stats.intactBonds += bond.state == BondState::Intact;
    const std::size_t count = stats.sphereContacts + stats.wallContacts;
    stats.meanForce = count ? total / static_cast<double>(count) : 0.0;
    return stats;
}

void Simulation::failWithDiagnostic(const std::string& cause, const std::vector<int>& spheres) const {
    std::ostringstream out;
    out << "the run was stopped at step " << steps_ << " (t = " << time_ << " s, dt = " << dt_ << " s): " << cause;
    int shown = 0;
    for (int s : spheres) {
        if (s < 0 || shown++ >= 6) continue;
        out << "\n  sphere " << s;
        if (clumpOf_[s] >= 0) out << " (clump " << clumpOf_[s] << ")";
        out << " at (" << pos_[s].x() << ", " << pos_[s].y() << ", " << pos_[s].z() << ") m, velocity ("
            << vel_[s].x() << ", " << vel_[s].y() << ", " << vel_[s].z() << ") m/s, radius " << radius_[s] << " m";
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
              << settings_.maxOverlapRatio << ") between sphere " << worst->i << " and "
              << (worst->j >= 0 ? "sphere " + std::to_string(worst->j)
                                : "wall '" + walls_[-(worst->j + 1)].name + "'")
              << ". Likely cause: a time step above the critical one for these stiffnesses, bodies created "
                 "overlapping, or a load too large for the contact stiffness.";
        failWithDiagnostic(cause.str(), {worst->i, worst->j});
    }
    if (bodiesInvalid_) {
        std::vector<int> culprits;
        for (std::size_t s = 0; s < radius_.size(); ++s) {
            const bool bad = !(pos_[s].allFinite() && vel_[s].allFinite()) ||
                             (pos_[s].array() < settings_.domainMin.array()).any() ||
                             (pos_[s].array() > settings_.domainMax.array()).any();
            if (bad) culprits.push_back(static_cast<int>(s));
        }
        const bool nonFinite = std::any_of(culprits.begin(), culprits.end(), [&](int s) {
            return !(pos_[s].allFinite() && vel_[s].allFinite());
        });
        failWithDiagnostic(
            std::to_string(culprits.size()) + (nonFinite ? " bodies have a non-finite (NaN or infinite) state. "
                                                           "Likely cause: a time step above the critical one."
                                                         : " bodies left the domain. Likely cause: a missing "
                                                           "or too soft wall, or an unstable run."),
            culprits);
    }
}

void Simulation::checkEnergyGuard() {
    const EnergyLedger e = energy();
    const double scale = std::abs(e.kinetic) + std::abs(e.contactStrain) + std::abs(e.bondStrain) +
                         std::abs(e.boundaryWork) + e.frictionDissipated + e.dampingDissipated +
                         e.dashpotDissipated + e.bondBreakReleased;
    energyScale_ = std::max(energyScale_, scale);
    const double residual = std::abs(e.residual());
    if (energyScale_ > 0 && residual > settings_.maxEnergyResidualRatio * energyScale_) {
        std::ostringstream cause;
        cause << "energy balance broken: residual " << residual << " J against an energy scale of "
              << energyScale_ << " J (limit " << settings_.maxEnergyResidualRatio
              << " of it). Likely cause: a time step above the critical one (critical estimate "
              << const_cast<Simulation*>(this)->criticalTimeStep() << " s).";
        // the fastest sphere is the most likely place to look
        int fastest = -1;
        double vmax = -1;
        for (std::size_t s = 0; s < radius_.size(); ++s)
            if (vel_[s].squaredNorm() > vmax) {
                vmax = vel_[s].squaredNorm();
                fastest = static_cast<int>(s);
            }
        failWithDiagnostic(cause.str(), {fastest});
    }
}

} // namespace bdem::core
