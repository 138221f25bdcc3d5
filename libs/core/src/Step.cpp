// One time step: contact forces per pair (row owner computes, stores the pair force), gather per body in
// a fixed order, central-difference integration, clumps, walls. See Simulation.h for the determinism
// argument.
#include "Geometry.h"
#include "bdem/base/Error.h"
#include "bdem/base/Progress.h"
#include "bdem/core/Simulation.h"

#include <omp.h>

#include <algorithm>
#include <cmath>

namespace bdem::core {

namespace {

/// Local damping of one force component (PFC): -alpha |F| sign(v).
[[gnu::always_inline]] inline double localDampingForce(double force, double velocity, double alpha) {
    if (velocity > 0) return -alpha * std::abs(force);
    if (velocity < 0) return alpha * std::abs(force);
    return 0.0;
}

/// Rotate a stored shear force into the current contact plane and with the pair's spin about the normal,
/// keeping its magnitude (an incremental shear spring must not grow or shrink under rigid rotation).
[[gnu::always_inline]] inline void rotateShearIntoPlane(Vec3& shear, const Vec3& n, double spinAboutNormal, double dt) {
    const double before = shear.squaredNorm();
    if (before == 0.0) return;
    shear -= shear.dot(n) * n;
    shear += (spinAboutNormal * dt) * n.cross(shear);
    const double after = shear.squaredNorm();
    if (after > 0.0) shear *= std::sqrt(before / after);
}

struct EnergyTally {
    double friction = 0, dashpot = 0, bondBreak = 0;
};

/// Result of one unbonded linear contact: the force on body i.
template <bool kDashpot, bool kEnergy>
[[gnu::always_inline]] inline Vec3 frictionalContact(const Vec3& n, double overlap, const Vec3& vRel, double spin, const ContactLaw& law,
                              double rootEffectiveMass, double dt, Vec3& shear, Vec3& shearTotal,
                              EnergyTally& tally) {
    const double vn = vRel.dot(n);
    const Vec3 vt = vRel - vn * n;
    rotateShearIntoPlane(shear, n, spin, dt);
    shear += (law.ks * dt) * vt;
    double normal = law.kn * overlap; // compressive magnitude
    const double limit = law.mu * normal;
    const double s2 = shear.squaredNorm();
    if (s2 > limit * limit) {
        const double magnitude = std::sqrt(s2);
        if constexpr (kEnergy)
            if (law.ks > 0) tally.friction += limit * (magnitude - limit) / law.ks;
        shear *= limit / magnitude;
    }
    shearTotal = shear;
    if constexpr (kDashpot) {
        const double cn = law.dashpotNormal * rootEffectiveMass;
        const double cs = law.dashpotShear * rootEffectiveMass;
        normal -= cn * vn;
        shearTotal += cs * vt;
        if constexpr (kEnergy) tally.dashpot += (cn * vn * vn + cs * vt.squaredNorm()) * dt;
    }
    return shearTotal - normal * n;
}

} // namespace

template <bool kBonds, bool kDashpot, bool kEnergy>
void Simulation::computePairForces() {
    const std::size_t materialCount = materials_.size();
    const double dt = dt_;
    const double maxOverlap = settings_.maxOverlapRatio;
    const int threads = settings_.threads;
    alarms_.assign(static_cast<std::size_t>(threads), OverlapAlarm{});
    std::vector<std::vector<BondBreak>> threadBreaks(kBonds ? threads : 0);

#pragma omp parallel num_threads(threads)
    {
        const int t = omp_get_thread_num();
        OverlapAlarm alarm;
        const auto [rowBegin, rowEnd] = rowsOf(forceSplit_, t, omp_get_num_threads());
        for (std::size_t i = rowBegin; i < rowEnd; ++i) {
            const Vec3 xi = pos_[i], vi = vel_[i], wi = omega_[i];
            const double ri = radius_[i];
            const double rootMi = kDashpot ? std::sqrt(sphereMass_[i]) : 0.0;
            const ContactLaw* lawRow = &pairLaw_[static_cast<std::size_t>(material_[i]) * materialCount];
            Vec3 fi = Vec3::Zero(), ti = Vec3::Zero();
            EnergyTally tally;
            for (int p = pairStart_[i]; p < pairStart_[i + 1]; ++p) {
                const std::int32_t j = pairJ_[p];
                const Vec3 d = pos_[j] - xi;
                const double dist2 = d.squaredNorm();
                const double rj = radius_[j];
                const double reach = ri + rj;
                PairHistory& hist = pairHist_[p];
                const bool bonded = kBonds && hist.bond >= 0;
                if (!bonded && dist2 >= reach * reach) {
                    if (hist.touching) {
                        if constexpr (kEnergy) {
                            const double ks = lawRow[material_[j]].ks;
                            if (ks > 0) tally.friction += 0.5 * hist.shear.squaredNorm() / ks;
                        }
                        hist.touching = 0;
                        hist.shear.setZero();
                        pairForce_[p].setZero();
                        pairTorqueJ_[p].setZero();
                    }
                    continue;
                }
                hist.touching = 1;
                const double dist = std::sqrt(dist2);
                const Vec3 nrm = d * (1.0 / dist);
                const double overlap = reach - dist;
                if (overlap > maxOverlap * std::min(ri, rj) && overlap / std::min(ri, rj) > alarm.ratio)
                    alarm = OverlapAlarm{static_cast<int>(i), j, overlap / std::min(ri, rj)};
                const double ai = ri - 0.5 * overlap, aj = rj - 0.5 * overlap;
                const Vec3 vRel = (vel_[j] - omega_[j].cross(aj * nrm)) - (vi + wi.cross(ai * nrm));
                const double spin = 0.5 * (wi + omega_[j]).dot(nrm);
                const ContactLaw& law = lawRow[material_[j]];
                Vec3 f, shearTotal;
                if (bonded) {
                    // Contact bond: no slip, carries tension, breaks in tension or shear.
                    Bond& bond = bonds_[hist.bond];
                    rotateShearIntoPlane(hist.shear, nrm, spin, dt);
                    const double vn = vRel.dot(nrm);
                    hist.shear += (law.ks * dt) * (vRel - vn * nrm);
                    const double normal = law.kn * overlap; // negative in tension
                    const double shearMagnitude = hist.shear.norm();
                    const bool tension = -normal >= bond.strength.normal;
                    const bool sheared = !tension && shearMagnitude >= bond.strength.shear;
                    if (tension || sheared) {
                        BondBreak record;
                        record.time = time_;
                        record.step = steps_;
                        record.bond = hist.bond;
                        record.sphereI = static_cast<std::int32_t>(i);
                        record.sphereJ = j;
                        record.group = group_[i];
                        record.mode = tension ? BondState::BrokenTension : BondState::BrokenShear;
                        record.position = xi + ai * nrm;
                        record.normalForce = normal;
                        record.shearForce = shearMagnitude;
                        threadBreaks[t].push_back(record);
                        bond.state = record.mode;
                        hist.bond = -1;
                        if (tension || overlap <= 0) {
                            if constexpr (kEnergy)
                                tally.bondBreak += 0.5 * normal * normal / law.kn +
                                                   (law.ks > 0 ? 0.5 * hist.shear.squaredNorm() / law.ks : 0.0);
                            hist.shear.setZero();
                            hist.touching = 0;
                            pairForce_[p].setZero();
                            pairTorqueJ_[p].setZero();
                            continue;
                        }
                        // Broken in shear while in compression: from now on an ordinary frictional contact.
                        const double limit = law.mu * normal;
                        if (shearMagnitude > limit) {
                            if constexpr (kEnergy)
                                if (law.ks > 0)
                                    tally.bondBreak += 0.5 * (shearMagnitude * shearMagnitude - limit * limit) / law.ks;
                            hist.shear *= limit / shearMagnitude;
                        }
                    }
                    shearTotal = hist.shear;
                    double normalTotal = normal;
                    if constexpr (kDashpot) {
                        const double root = hist.rootEffectiveMass;
                        const double cn = law.dashpotNormal * root;
                        const double cs = law.dashpotShear * root;
                        const Vec3 vt = vRel - vn * nrm;
                        normalTotal -= cn * vn;
                        shearTotal += cs * vt;
                        if constexpr (kEnergy) tally.dashpot += (cn * vn * vn + cs * vt.squaredNorm()) * dt;
                    }
                    f = shearTotal - normalTotal * nrm;
                } else {
                    f = frictionalContact<kDashpot, kEnergy>(nrm, overlap, vRel, spin, law, hist.rootEffectiveMass,
                                                             dt, hist.shear, shearTotal, tally);
                }
                const Vec3 moment = nrm.cross(shearTotal);
                fi += f;
                ti += ai * moment;
                pairForce_[p] = f;
                pairTorqueJ_[p] = aj * moment;
            }
            // walls: the wall is body j with infinite mass
            for (int k = wallStart_[i]; k < wallStart_[i + 1]; ++k) {
                WallContact& contact = wallContacts_[k];
                const Wall& wall = walls_[contact.wall];
                const detail::WallGeometry geometry = detail::wallContactGeometry(wall, contact.facet, xi);
                const Vec3 nrm = geometry.normal;
                const double dist = geometry.distance;
                const double overlap = ri - dist;
                const ContactLaw& law = wallLaw_[static_cast<std::size_t>(contact.wall) * materialCount + material_[i]];
                if (overlap <= 0) {
                    if constexpr (kEnergy)
                        if (law.ks > 0) tally.friction += 0.5 * contact.shear.squaredNorm() / law.ks;
                    contact.shear.setZero();
                    contact.force.setZero();
                    continue;
                }
                if (overlap > maxOverlap * ri && overlap / ri > alarm.ratio)
                    alarm = OverlapAlarm{static_cast<int>(i), -(contact.wall + 1), overlap / ri};
                const Vec3 vRel = wall.velocity - (vi + wi.cross(dist * nrm));
                Vec3 shearTotal;
                const Vec3 f = frictionalContact<kDashpot, kEnergy>(nrm, overlap, vRel, 0.0, law, rootMi, dt,
                                                                    contact.shear, shearTotal, tally);
                fi += f;
                ti += dist * nrm.cross(shearTotal);
                contact.force = f;
            }
            force_[i] = fi;
            torque_[i] = ti;
            if constexpr (kEnergy) {
                energyAcc_[i].friction += tally.friction;
                energyAcc_[i].dashpot += tally.dashpot;
                energyAcc_[i].bondBreak += tally.bondBreak;
            }
        }
        alarms_[t] = alarm;
    }
    if constexpr (kBonds) {
        std::vector<BondBreak> fresh;
        for (auto& list : threadBreaks) fresh.insert(fresh.end(), list.begin(), list.end());
        // Sorting by bond index gives one order whatever the thread count.
        std::sort(fresh.begin(), fresh.end(), [](const BondBreak& a, const BondBreak& b) { return a.bond < b.bond; });
        for (const BondBreak& record : fresh) {
            (record.mode == BondState::BrokenTension ? brokenTension_ : brokenShear_)++;
            breaks_.push_back(record);
        }
    }
}

void Simulation::gatherAndIntegrate(bool keepPrevious) {
    const double dt = dt_;
    const double alpha = settings_.localDamping;
    const Vec3 g = settings_.gravity;
    const double halfSkin2 = 0.25 * skin_ * skin_;
    const bool energyOn = settings_.trackEnergy;
    const Vec3 domainMin = settings_.domainMin, domainMax = settings_.domainMax;
    const bool bounded = (domainMin.array() > -INFINITY).any() || (domainMax.array() < INFINITY).any();
    bool rebuild = false, broken = false;

#pragma omp parallel num_threads(settings_.threads) reduction(|| : rebuild, broken)
    {
    const auto [rowBegin, rowEnd] = rowsOf(gatherSplit_, omp_get_thread_num(), omp_get_num_threads());
    for (std::size_t j = rowBegin; j < rowEnd; ++j) {
        Vec3 f = force_[j], t = torque_[j];
        for (int q = revStart_[j]; q < revStart_[j + 1]; ++q) {
            const std::int32_t p = revPair_[q];
            f -= pairForce_[p];
            t += pairTorqueJ_[p];
        }
        force_[j] = f;
        torque_[j] = t;
        if (clumpOf_[j] >= 0) continue;
        const unsigned dofs = dofs_[j];
        const Vec3 total = f + sphereMass_[j] * g;
        Vec3 v = vel_[j], w = omega_[j];
        Vec3 damping = Vec3::Zero(), dampingTorque = Vec3::Zero();
        if (alpha > 0) {
            for (int k = 0; k < 3; ++k) {
                damping[k] = localDampingForce(total[k], v[k], alpha);
                dampingTorque[k] = localDampingForce(t[k], w[k], alpha);
            }
        }
        Vec3 vNew = v + (dt * invMass_[j]) * (total + damping);
        Vec3 wNew = w + (dt * invInertia_[j]) * (t + dampingTorque);
        if (dofs != FreeDofs) {
            double work = 0;
            for (int k = 0; k < 3; ++k)
                if (dofs & (1u << k)) {
                    vNew[k] = v[k];
                    work -= f[k] * v[k]; // the contacts' reaction on the rest of the system
                }
            if (dofs & FixRotation) {
                wNew = w;
                work -= t.dot(w);
            }
            if (energyOn) energyAcc_[j].boundary += work * dt;
        }
        if (energyOn && alpha > 0)
            energyAcc_[j].damping -= (damping.dot(v + vNew) + dampingTorque.dot(w + wNew)) * (0.5 * dt);
        const Vec3 x = pos_[j] + dt * vNew;
        if (keepPrevious) {
            velPrev_[j] = v;
            omegaPrev_[j] = w;
        }
        vel_[j] = vNew;
        omega_[j] = wNew;
        pos_[j] = x;
        rebuild = rebuild || (x - posAtBuild_[j]).squaredNorm() > halfSkin2;
        // x - x is NaN for NaN or infinite x, so one test covers non-finite states.
        const double probe = (x.x() - x.x()) + (x.y() - x.y()) + (x.z() - x.z()) + (vNew.x() - vNew.x()) +
                             (vNew.y() - vNew.y()) + (vNew.z() - vNew.z()) + (wNew.x() - wNew.x()) +
                             (wNew.y() - wNew.y()) + (wNew.z() - wNew.z());
        broken = broken || probe != 0.0;
        if (bounded)
            broken = broken || x.x() < domainMin.x() || x.y() < domainMin.y() || x.z() < domainMin.z() ||
                     x.x() > domainMax.x() || x.y() > domainMax.y() || x.z() > domainMax.z();
    }
    }
    if (rebuild) needsRebuild_ = true;
    if (broken) bodiesInvalid_ = true;
}

namespace {
/// Rotate vector v about coordinate axis k by angle theta.
inline Vec3 rotateAboutAxis(const Vec3& v, int k, double theta) {
    const double c = std::cos(theta), s = std::sin(theta);
    const int a = (k + 1) % 3, b = (k + 2) % 3;
    Vec3 r = v;
    r[a] = c * v[a] - s * v[b];
    r[b] = s * v[a] + c * v[b];
    return r;
}
} // namespace

void Simulation::integrateClumps(bool keepPrevious) {
    const std::size_t clumps = clumpMass_.size();
    if (clumps == 0) return;
    const double dt = dt_;
    const double alpha = settings_.localDamping;
    const Vec3 g = settings_.gravity;
    const double halfSkin2 = 0.25 * skin_ * skin_;
    bool rebuild = false, broken = false;
#pragma omp parallel for schedule(static) num_threads(settings_.threads) reduction(|| : rebuild, broken)
    for (std::size_t c = 0; c < clumps; ++c) {
        const Vec3 centre = clumpPos_[c];
        Vec3 f = Vec3::Zero(), t = Vec3::Zero();
        for (int s = clumpBegin_[c]; s < clumpEnd_[c]; ++s) {
            f += force_[s];
            t += torque_[s] + (pos_[s] - centre).cross(force_[s]);
        }
        clumpForce_[c] = f;
        clumpTorque_[c] = t;
        const double mass = clumpMass_[c];
        f += mass * g + clumpExtForce_[c];
        t += clumpExtTorque_[c];
        const unsigned dofs = clumpDofs_[c];
        const Vec3 v = clumpVel_[c], w = clumpOmega_[c];
        Vec3 damping = Vec3::Zero(), dampingTorque = Vec3::Zero();
        if (alpha > 0)
            for (int k = 0; k < 3; ++k) {
                damping[k] = localDampingForce(f[k], v[k], alpha);
                dampingTorque[k] = localDampingForce(t[k], w[k], alpha);
            }
        const double scale = clumpScale(c); // density scaling: inertia only, the weight stays real
        Vec3 vNew = v + (dt / (scale * mass)) * (f + damping);
        double prescribedWork = 0;
        for (int k = 0; k < 3; ++k)
            if (dofs & (1u << k)) {
                vNew[k] = v[k];
                prescribedWork -= clumpForce_[c][k] * v[k];
            }
        if (dofs & FixRotation) prescribedWork -= clumpTorque_[c].dot(w);
        Quat q = clumpQuat_[c];
        Vec3 wNew = w;
        if (dofs & FixRotation) {
            // Kinematic rotation at the prescribed angular velocity.
            const double angle = w.norm() * dt;
            if (angle > 0) q = (Quat(Eigen::AngleAxisd(angle, w.normalized())) * q).normalized();
        } else {
            // Angular momentum in the space frame takes the torque impulse; the free-rotor drift is the
            // symmetric splitting of Dullweber, Leimkuhler & McLachlan (1997): exact |L|, bounded energy error.
            const Vec3 angMom = clumpAngMom_[c] + dt * (t + dampingTorque);
            const Vec3 inertia = scale * clumpInertia_[c];
            Mat3 rotation = q.toRotationMatrix();
            Vec3 pi = rotation.transpose() * angMom;
            const int order[5] = {0, 1, 2, 1, 0};
            const double fraction[5] = {0.5, 0.5, 1.0, 0.5, 0.5};
            for (int k = 0; k < 5; ++k) {
                const int axis = order[k];
                const double theta = fraction[k] * dt * pi[axis] / inertia[axis];
                pi = rotateAboutAxis(pi, axis, -theta);
                Eigen::Vector3d unit = Eigen::Vector3d::Zero();
                unit[axis] = 1.0;
                q = q * Quat(Eigen::AngleAxisd(theta, unit));
            }
            q.normalize();
            rotation = q.toRotationMatrix();
            clumpAngMom_[c] = angMom;
            wNew = rotation * pi.cwiseQuotient(inertia);
        }
        if (settings_.trackEnergy) {
            clumpDampingAcc_[c] -= (damping.dot(v + vNew) + dampingTorque.dot(w + wNew)) * (0.5 * dt);
            // external loads work on free components only; prescribed ones exchange work with the contacts
            Vec3 loadForce = clumpExtForce_[c], loadTorque = clumpExtTorque_[c];
            for (int k = 0; k < 3; ++k)
                if (dofs & (1u << k)) loadForce[k] = 0;
            if (dofs & FixRotation) loadTorque.setZero();
            clumpWorkAcc_[c] += (loadForce.dot(v + vNew) + loadTorque.dot(w + wNew)) * (0.5 * dt) + prescribedWork * dt;
        }
        if (keepPrevious) {
            clumpPosPrev_[c] = centre;
            clumpVelPrev_[c] = v;
            clumpQuatPrev_[c] = clumpQuat_[c];
        }
        clumpVel_[c] = vNew;
        clumpOmega_[c] = wNew;
        clumpPos_[c] = centre + dt * vNew;
        clumpQuat_[c] = q;
        const Mat3 rotation = q.toRotationMatrix();
        for (int s = clumpBegin_[c]; s < clumpEnd_[c]; ++s) {
            const Vec3 arm = rotation * memberOffset_[s];
            const Vec3 x = clumpPos_[c] + arm;
            pos_[s] = x;
            vel_[s] = vNew + wNew.cross(arm);
            omega_[s] = wNew;
            rebuild = rebuild || (x - posAtBuild_[s]).squaredNorm() > halfSkin2;
        }
        broken = broken || !(clumpPos_[c].allFinite() && vNew.allFinite() && wNew.allFinite());
    }
    if (rebuild) needsRebuild_ = true;
    if (broken) bodiesInvalid_ = true;
}

void Simulation::updateWalls() {
    if (walls_.empty()) return;
    for (Wall& wall : walls_) wall.force.setZero();
    for (const WallContact& contact : wallContacts_) walls_[contact.wall].force += contact.force;
    const double halfSkin = 0.5 * skin_;
    for (Wall& wall : walls_) {
        // power the wall puts into the spheres, with the velocity the contacts saw this step
        boundaryWork_ += wall.force.dot(wall.velocity) * dt_;
        if (wall.servo) {
            const double measured = wall.force.dot(wall.servoAxis);
            const double speed = std::clamp(wall.servoGain * (wall.servoTargetForce - measured),
                                            -wall.servoMaxSpeed, wall.servoMaxSpeed);
            wall.velocity = speed * wall.servoAxis;
        }
        wall.lastMove.setZero();
        if (wall.velocity.isZero(0.0)) continue;
        const Vec3 move = dt_ * wall.velocity;
        wall.lastMove = move;
        if (wall.kind == WallKind::Plane) {
            wall.point += move;
        } else {
            for (auto& facet : wall.facets)
                for (Vec3& v : facet) v += move;
        }
        wall.displacementSinceBuild += move;
        if (wall.displacementSinceBuild.norm() > halfSkin) needsRebuild_ = true;
    }
}

void Simulation::step(std::int64_t count) {
    if (!ready_) {
        ensureReady();
        if (dt_ > 0) refreshTimeStep();
    }
    if (!(dt_ > 0))
        throw InputError("engine: the time step is not set; call setTimeStep with a value below the critical one");
    const bool bonds = !bonds_.empty();
    const bool dashpot = anyDashpot_;
    const bool energyOn = settings_.trackEnergy;
    using Kernel = void (Simulation::*)();
    // The kernel is chosen once: a scene without bonds, dashpots or energy tracking runs code with none.
    static constexpr Kernel kernels[8] = {
        &Simulation::computePairForces<false, false, false>, &Simulation::computePairForces<false, false, true>,
        &Simulation::computePairForces<false, true, false>,  &Simulation::computePairForces<false, true, true>,
        &Simulation::computePairForces<true, false, false>,  &Simulation::computePairForces<true, false, true>,
        &Simulation::computePairForces<true, true, false>,   &Simulation::computePairForces<true, true, true>};
    const Kernel kernel = kernels[(bonds ? 4 : 0) + (dashpot ? 2 : 0) + (energyOn ? 1 : 0)];
    for (std::int64_t k = 0; k < count; ++k) {
        if (needsRebuild_) {
            buildNeighbours();
            needsRebuild_ = false;
            refreshTimeStep();
        }
        for (const auto& [clump, load] : clumpLoads_)
            load(time_, clumpPos_[clump], clumpQuat_[clump], clumpExtForce_[clump], clumpExtTorque_[clump]);
        (this->*kernel)();
        const bool keepPrevious = energyOn && (k + 1 == count || (steps_ + 1) % settings_.guardInterval == 0);
        gatherAndIntegrate(keepPrevious);
        integrateClumps(keepPrevious);
        updateWalls();
        time_ += dt_;
        ++steps_;
        if (keepPrevious) previousKeptAt_ = steps_;
        checkGuardsAfterStep();
        if (energyOn && steps_ % settings_.guardInterval == 0) checkEnergyGuard();
    }
    addSphereSteps(static_cast<double>(count) * static_cast<double>(radius_.size()));
}

} // namespace bdem::core
