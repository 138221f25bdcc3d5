// Scene construction, control and state access of the engine. The step itself is in Step.cpp, the
// neighbour search in Neighbours.cpp and the diagnostics (time step, energy, guards) in Diagnostics.cpp.
#include "bdem/core/Simulation.h"

#include "bdem/base/Error.h"

#include <algorithm>
#include <cmath>
#include <numbers>

namespace bdem::core {

namespace {
void requireIndex(std::size_t index, std::size_t count, const std::string& what) {
    if (index >= count)
        throw InputError("engine", what, std::to_string(index),
                         "[0, " + std::to_string(count) + ")" + (count == 0 ? " (none defined yet)" : ""));
}
void requireFinite(const Vec3& v, const std::string& where, const std::string& key) {
    if (!v.allFinite())
        throw InputError(where, key, "non-finite vector", "finite components");
}
} // namespace

void Simulation::setSettings(const Settings& s) {
    const std::string where = "engine settings";
    requireFinite(s.gravity, where, "gravity");
    requireInRange(s.localDamping, 0.0, 1.0, true, false, where, "localDamping");
    requireNonNegative(s.neighbourSkin, where, "neighbourSkin");
    requireInRange(s.threads, 1, 1024, true, true, where, "threads");
    requirePositive(s.maxOverlapRatio, where, "maxOverlapRatio");
    requirePositive(s.maxEnergyResidualRatio, where, "maxEnergyResidualRatio");
    requireInRange(s.guardInterval, 1, 1e9, true, true, where, "guardInterval");
    if (s.neighbourSkin != settings_.neighbourSkin || s.stiffnessConvention != settings_.stiffnessConvention)
        ready_ = false;
    const bool gravityChanged = s.gravity != settings_.gravity;
    const bool threadsChanged = s.threads != settings_.threads;
    if (s.trackEnergy && !settings_.trackEnergy) ready_ = false; // allocate the ledger's arrays
    settings_ = s;
    lawsDirty_ = true;
    if (gravityChanged && energyStarted_ && ready_) rebaselineEnergy();
    if (threadsChanged && ready_) balanceWork();
}

int Simulation::addMaterial(const Material& material) {
    material.validate();
    materials_.push_back(material);
    lawsDirty_ = true;
    return static_cast<int>(materials_.size() - 1);
}

int Simulation::addSphere(const Vec3& position, double radius, int material, const Vec3& velocity, int group) {
    requirePositive(radius, "sphere", "radius");
    requireFinite(position, "sphere", "position");
    requireFinite(velocity, "sphere", "velocity");
    requireIndex(static_cast<std::size_t>(material), materials_.size(), "material");
    const double mass = materials_[material].density * 4.0 / 3.0 * std::numbers::pi * radius * radius * radius;
    pos_.push_back(position);
    vel_.push_back(velocity);
    omega_.push_back(Vec3::Zero());
    force_.push_back(Vec3::Zero());
    torque_.push_back(Vec3::Zero());
    radius_.push_back(radius);
    sphereMass_.push_back(mass);
    invMass_.push_back(1.0 / mass);
    invInertia_.push_back(1.0 / (0.4 * mass * radius * radius));
    material_.push_back(material);
    clumpOf_.push_back(-1);
    group_.push_back(group);
    dofs_.push_back(FreeDofs);
    memberOffset_.push_back(Vec3::Zero());
    bondPartners_.emplace_back();
    freeSpheres_.push_back(static_cast<std::int32_t>(radius_.size() - 1));
    ready_ = false;
    return static_cast<int>(radius_.size() - 1);
}

int Simulation::addClump(const std::vector<Vec3>& centres, const std::vector<double>& radii, int material,
                         const MassProperties* solid, int group) {
    if (centres.empty() || centres.size() != radii.size())
        throw InputError("clump: need at least one member and one radius per member centre");
    requireIndex(static_cast<std::size_t>(material), materials_.size(), "material");
    for (std::size_t k = 0; k < centres.size(); ++k) {
        requirePositive(radii[k], "clump member", "radius");
        requireFinite(centres[k], "clump member", "position");
    }
    const MassProperties props =
        solid ? *solid : sphereUnionMassProperties(centres, radii, materials_[material].density);
    requirePositive(props.mass, "clump", "mass");
    const PrincipalAxes principal = principalAxes(props.inertia);
    for (int k = 0; k < 3; ++k) requirePositive(principal.moments[k], "clump", "principal inertia");

    const int c = static_cast<int>(clumpMass_.size());
    clumpBegin_.push_back(static_cast<std::int32_t>(radius_.size()));
    const Mat3 toBody = principal.axes.transpose();
    for (std::size_t k = 0; k < centres.size(); ++k) {
        pos_.push_back(centres[k]);
        vel_.push_back(Vec3::Zero());
        omega_.push_back(Vec3::Zero());
        force_.push_back(Vec3::Zero());
        torque_.push_back(Vec3::Zero());
        radius_.push_back(radii[k]);
        sphereMass_.push_back(props.mass); // the body's mass: used for effective masses at contacts
        invMass_.push_back(0.0);
        invInertia_.push_back(0.0);
        material_.push_back(material);
        clumpOf_.push_back(c);
        group_.push_back(group);
        dofs_.push_back(FreeDofs);
        memberOffset_.push_back(toBody * (centres[k] - props.centroid));
        bondPartners_.emplace_back();
    }
    clumpEnd_.push_back(static_cast<std::int32_t>(radius_.size()));
    clumpPos_.push_back(props.centroid);
    clumpVel_.push_back(Vec3::Zero());
    clumpOmega_.push_back(Vec3::Zero());
    clumpAngMom_.push_back(Vec3::Zero());
    clumpInertia_.push_back(principal.moments);
    clumpForce_.push_back(Vec3::Zero());
    clumpTorque_.push_back(Vec3::Zero());
    clumpExtForce_.push_back(Vec3::Zero());
    clumpExtTorque_.push_back(Vec3::Zero());
    clumpQuat_.push_back(Quat(principal.axes).normalized());
    clumpMass_.push_back(props.mass);
    clumpDofs_.push_back(FreeDofs);
    clumpDampingAcc_.push_back(0.0);
    clumpWorkAcc_.push_back(0.0);
    ready_ = false;
    return c;
}

int Simulation::addBond(int i, int j, const BondStrength& strength) {
    requireIndex(static_cast<std::size_t>(i), radius_.size(), "bond sphere");
    requireIndex(static_cast<std::size_t>(j), radius_.size(), "bond sphere");
    requirePositive(strength.normal, "bond", "normalStrength");
    requirePositive(strength.shear, "bond", "shearStrength");
    if (i == j) throw InputError("bond: a sphere cannot be bonded to itself (sphere " + std::to_string(i) + ")");
    if (clumpOf_[i] >= 0 && clumpOf_[i] == clumpOf_[j])
        throw InputError("bond: spheres " + std::to_string(i) + " and " + std::to_string(j) +
                         " are members of one clump, which is already rigid");
    if (i > j) std::swap(i, j);
    const double gap = (pos_[j] - pos_[i]).norm() - radius_[i] - radius_[j];
    if (std::abs(gap) > 1e-6 * std::min(radius_[i], radius_[j]))
        throw InputError("bond: spheres " + std::to_string(i) + " and " + std::to_string(j) +
                         " are not touching (gap " + formatNumber(gap) + " m); bonds join tangent spheres");
    Bond bond;
    bond.i = i;
    bond.j = j;
    bond.strength = strength;
    bonds_.push_back(bond);
    bondPartners_[i].push_back(j);
    ready_ = false;
    return static_cast<int>(bonds_.size() - 1);
}

int Simulation::addPlane(const std::string& name, const Vec3& point, const Vec3& normal,
                         const WallMaterial& material) {
    material.validate();
    requireFinite(point, "wall '" + name + "'", "point");
    if (!(normal.norm() > 0) || !normal.allFinite())
        throw InputError("wall '" + name + "'", "normal", "zero or non-finite", "a non-zero finite vector");
    Wall wall;
    wall.kind = WallKind::Plane;
    wall.name = name;
    wall.point = point;
    wall.normal = normal.normalized();
    wall.material = material;
    wall.servoAxis = wall.normal;
    walls_.push_back(wall);
    lawsDirty_ = true;
    ready_ = false;
    return static_cast<int>(walls_.size() - 1);
}

int Simulation::addMesh(const std::string& name, const std::vector<std::array<Vec3, 3>>& facets,
                        const WallMaterial& material) {
    material.validate();
    if (facets.empty()) throw InputError("wall '" + name + "': a mesh wall needs at least one facet");
    for (std::size_t f = 0; f < facets.size(); ++f) {
        const Vec3 normal = (facets[f][1] - facets[f][0]).cross(facets[f][2] - facets[f][0]);
        if (!(normal.norm() > 0) || !normal.allFinite())
            throw InputError("wall '" + name + "'", "facet " + std::to_string(f), "degenerate triangle",
                             "three distinct, non-collinear finite vertices");
    }
    Wall wall;
    wall.kind = WallKind::Mesh;
    wall.name = name;
    wall.facets = facets;
    wall.material = material;
    walls_.push_back(wall);
    lawsDirty_ = true;
    ready_ = false;
    return static_cast<int>(walls_.size() - 1);
}

void Simulation::setWallVelocity(int w, const Vec3& velocity) {
    requireIndex(static_cast<std::size_t>(w), walls_.size(), "wall");
    requireFinite(velocity, "wall '" + walls_[w].name + "'", "velocity");
    walls_[w].velocity = velocity;
}

void Simulation::setWallServo(int w, const Vec3& axis, double targetForce, double gain, double maxSpeed) {
    requireIndex(static_cast<std::size_t>(w), walls_.size(), "wall");
    const std::string where = "wall '" + walls_[w].name + "' servo";
    if (!(axis.norm() > 0)) throw InputError(where, "axis", "zero vector", "a non-zero vector");
    requirePositive(gain, where, "gain");
    requirePositive(maxSpeed, where, "maxSpeed");
    Wall& wall = walls_[w];
    wall.servo = true;
    wall.servoAxis = axis.normalized();
    wall.servoTargetForce = targetForce;
    wall.servoGain = gain;
    wall.servoMaxSpeed = maxSpeed;
}

void Simulation::clearWallServo(int w) {
    requireIndex(static_cast<std::size_t>(w), walls_.size(), "wall");
    walls_[w].servo = false;
}

void Simulation::setSphereVelocity(int s, const Vec3& velocity, const Vec3& angularVelocity) {
    requireIndex(static_cast<std::size_t>(s), radius_.size(), "sphere");
    if (clumpOf_[s] >= 0) throw InputError("sphere " + std::to_string(s) + " is a clump member: set the clump's velocity");
    // A velocity set by hand is energy put in from outside: book it so the balance still closes.
    const double before = freeKineticEnergyOfSphere(s);
    vel_[s] = velocity;
    omega_[s] = angularVelocity;
    if (velPrev_.size() == radius_.size()) {
        velPrev_[s] = velocity;
        omegaPrev_[s] = angularVelocity;
    }
    if (energyStarted_) boundaryWork_ += freeKineticEnergyOfSphere(s) - before;
}

double Simulation::freeKineticEnergyOfSphere(int s) const {
    const bool shadow = velPrev_.size() == radius_.size() && (previousKeptAt_ == steps_ || steps_ == 0);
    const Vec3& v = vel_[s];
    const Vec3& w = omega_[s];
    const Vec3& vOld = shadow ? velPrev_[s] : v;
    const Vec3& wOld = shadow ? omegaPrev_[s] : w;
    double energy = 0;
    for (int k = 0; k < 3; ++k)
        if (!(dofs_[s] & (1u << k))) energy += 0.5 * sphereMass_[s] * vOld[k] * v[k];
    if (!(dofs_[s] & FixRotation)) energy += 0.5 / invInertia_[s] * wOld.dot(w);
    return energy;
}

double Simulation::freeKineticEnergyOfClump(int c) const {
    const bool shadow = clumpVelPrev_.size() == clumpMass_.size() && (previousKeptAt_ == steps_ || steps_ == 0);
    const Vec3& v = clumpVel_[c];
    const Vec3& vOld = shadow ? clumpVelPrev_[c] : v;
    double energy = 0;
    for (int k = 0; k < 3; ++k)
        if (!(clumpDofs_[c] & (1u << k))) energy += 0.5 * clumpMass_[c] * vOld[k] * v[k];
    if (!(clumpDofs_[c] & FixRotation)) {
        const Vec3 pi = clumpQuat_[c].toRotationMatrix().transpose() * clumpAngMom_[c];
        energy += 0.5 * pi.cwiseProduct(pi).cwiseQuotient(clumpInertia_[c]).sum();
    }
    return energy;
}

void Simulation::rebaselineEnergy() {
    if (!energyStarted_) return;
    const EnergyLedger e = energy();
    initialEnergy_ += e.residual();
    energyScale_ = 0;
}

void Simulation::setSphereDofs(int s, unsigned mask) {
    requireIndex(static_cast<std::size_t>(s), radius_.size(), "sphere");
    dofs_[s] = static_cast<std::uint8_t>(mask & FixAll);
}

void Simulation::setClumpVelocity(int c, const Vec3& velocity, const Vec3& angularVelocity) {
    requireIndex(static_cast<std::size_t>(c), clumpMass_.size(), "clump");
    const double before = freeKineticEnergyOfClump(c);
    clumpVel_[c] = velocity;
    clumpOmega_[c] = angularVelocity;
    if (clumpVelPrev_.size() == clumpMass_.size()) clumpVelPrev_[c] = velocity;
    const Mat3 rotation = clumpQuat_[c].toRotationMatrix();
    const Vec3 omegaBody = rotation.transpose() * angularVelocity;
    clumpAngMom_[c] = rotation * clumpInertia_[c].cwiseProduct(omegaBody);
    placeClumpMembers(c);
    if (energyStarted_) boundaryWork_ += freeKineticEnergyOfClump(c) - before;
}

void Simulation::setClumpDofs(int c, unsigned mask) {
    requireIndex(static_cast<std::size_t>(c), clumpMass_.size(), "clump");
    clumpDofs_[c] = static_cast<std::uint8_t>(mask & FixAll);
}

void Simulation::setClumpExternalLoad(int c, const Vec3& force, const Vec3& torque) {
    requireIndex(static_cast<std::size_t>(c), clumpMass_.size(), "clump");
    requireFinite(force, "clump load", "force");
    requireFinite(torque, "clump load", "torque");
    clumpExtForce_[c] = force;
    clumpExtTorque_[c] = torque;
}

void Simulation::setClumpLoad(int c, ClumpLoad load) {
    requireIndex(static_cast<std::size_t>(c), clumpMass_.size(), "clump");
    for (auto& entry : clumpLoads_)
        if (entry.first == c) {
            entry.second = std::move(load);
            return;
        }
    clumpLoads_.emplace_back(c, std::move(load));
}

void Simulation::placeClumpMembers(int c) {
    const Mat3 rotation = clumpQuat_[c].toRotationMatrix();
    for (int s = clumpBegin_[c]; s < clumpEnd_[c]; ++s) {
        const Vec3 arm = rotation * memberOffset_[s];
        pos_[s] = clumpPos_[c] + arm;
        vel_[s] = clumpVel_[c] + clumpOmega_[c].cross(arm);
        omega_[s] = clumpOmega_[c];
    }
}

void Simulation::rebuildLaws() {
    const std::size_t m = materials_.size();
    pairLaw_.assign(m * m, ContactLaw{});
    anyDashpot_ = false;
    for (std::size_t a = 0; a < m; ++a)
        for (std::size_t b = 0; b < m; ++b) {
            pairLaw_[a * m + b] = combine(materials_[a], materials_[b], settings_.stiffnessConvention);
            anyDashpot_ |= pairLaw_[a * m + b].zetaNormal > 0 || pairLaw_[a * m + b].zetaShear > 0;
        }
    wallLaw_.assign(walls_.size() * m, ContactLaw{});
    for (std::size_t w = 0; w < walls_.size(); ++w)
        for (std::size_t a = 0; a < m; ++a) {
            wallLaw_[w * m + a] = combine(materials_[a], walls_[w].material, settings_.stiffnessConvention);
            anyDashpot_ |= wallLaw_[w * m + a].zetaNormal > 0 || wallLaw_[w * m + a].zetaShear > 0;
        }
    lawsDirty_ = false;
}

void Simulation::ensureReady() {
    if (lawsDirty_) rebuildLaws();
    if (ready_) return;
    if (skin_ <= 0 || settings_.neighbourSkin > 0) {
        double meanRadius = 0;
        for (double r : radius_) meanRadius += r;
        meanRadius = radius_.empty() ? 0.0 : meanRadius / static_cast<double>(radius_.size());
        skin_ = settings_.neighbourSkin > 0 ? settings_.neighbourSkin : 0.2 * meanRadius;
    }
    freeSpheres_.clear();
    for (std::size_t s = 0; s < radius_.size(); ++s)
        if (clumpOf_[s] < 0) freeSpheres_.push_back(static_cast<std::int32_t>(s));
    for (std::size_t c = 0; c < clumpMass_.size(); ++c) placeClumpMembers(static_cast<int>(c));
    if (settings_.trackEnergy) {
        energyAcc_.resize(radius_.size());
        // before the first step the previous state is the current one
        velPrev_.resize(radius_.size());
        omegaPrev_.resize(radius_.size());
        for (std::size_t s = 0; s < radius_.size(); ++s) {
            velPrev_[s] = vel_[s];
            omegaPrev_[s] = omega_[s];
        }
        clumpPosPrev_ = clumpPos_;
        clumpVelPrev_ = clumpVel_;
        clumpQuatPrev_ = clumpQuat_;
        for (Wall& wall : walls_) wall.lastMove.setZero();
    }
    buildNeighbours();
    ready_ = true;
    if (!energyStarted_) {
        // the ledger starts here: nothing has been exchanged yet, whatever a restored state carried
        energyStarted_ = true;
        boundaryWork_ = 0;
        energyScale_ = 0;
        std::fill(energyAcc_.begin(), energyAcc_.end(), EnergyAccumulator{});
        std::fill(clumpDampingAcc_.begin(), clumpDampingAcc_.end(), 0.0);
        std::fill(clumpWorkAcc_.begin(), clumpWorkAcc_.end(), 0.0);
        initialEnergy_ = 0;
        initialEnergy_ = energy().mechanical();
    }
}

void Simulation::setTimeStep(double dt, bool allowAboveCritical) {
    requirePositive(dt, "engine", "timeStep");
    ensureReady();
    const double critical = criticalTimeStep();
    if (dt > critical && !allowAboveCritical)
        throw InputError("engine", "timeStep", formatNumber(dt),
                         "(0, " + formatNumber(critical) +
                             "]: the critical step of the current contacts and bonds; lower the step or the "
                             "safety factor");
    dt_ = dt;
    autoSafety_ = 0;
}

void Simulation::setAutomaticTimeStep(double safety) {
    requireInRange(safety, 0.0, 1.0, false, true, "engine", "timeStepSafety");
    autoSafety_ = safety;
    ensureReady();
    refreshTimeStep();
}

double Simulation::singleContactTimeStep() const {
    // One contact of the stiffest law against an immovable partner, on the lightest sphere body:
    // lambda = max(kn / m, ks (1/m + r^2/I)) with I = 0.4 m r^2.
    double largest = 0;
    for (std::size_t s = 0; s < radius_.size(); ++s) {
        const double invM = clumpOf_[s] >= 0 ? 1.0 / clumpMass_[clumpOf_[s]] : invMass_[s];
        for (const ContactLaw& law : pairLaw_) largest = std::max(largest, std::max(law.kn, 3.5 * law.ks) * invM);
        for (const ContactLaw& law : wallLaw_) largest = std::max(largest, std::max(law.kn, 3.5 * law.ks) * invM);
    }
    return largest > 0 ? 2.0 / std::sqrt(largest) : INFINITY;
}

void Simulation::refreshTimeStep() {
    const double critical = criticalTimeStep();
    if (autoSafety_ > 0) {
        dt_ = autoSafety_ * (std::isfinite(critical) ? critical : singleContactTimeStep());
    } else if (dt_ > critical) {
        ++aboveCritical_;
    }
}

bool Simulation::pairShearForce(int i, int j, Vec3& shear) const {
    if (i > j) std::swap(i, j);
    if (pairStart_.empty()) return false;
    const auto begin = pairJ_.begin() + pairStart_[i], end = pairJ_.begin() + pairStart_[i + 1];
    const auto it = std::lower_bound(begin, end, j);
    if (it == end || *it != j) return false;
    shear = pairHist_[static_cast<std::size_t>(it - pairJ_.begin())].shear;
    return true;
}

Vec3 Simulation::pairForce(int i, int j) const {
    const bool swapped = i > j;
    if (swapped) std::swap(i, j);
    if (pairStart_.empty()) return Vec3::Zero();
    const auto begin = pairJ_.begin() + pairStart_[i], end = pairJ_.begin() + pairStart_[i + 1];
    const auto it = std::lower_bound(begin, end, j);
    if (it == end || *it != j) return Vec3::Zero();
    const Vec3 f = pairForce_[static_cast<std::size_t>(it - pairJ_.begin())];
    return swapped ? Vec3(-f) : f;
}

std::vector<std::pair<int, int>> Simulation::candidatePairs() const {
    std::vector<std::pair<int, int>> pairs;
    if (pairStart_.empty()) return pairs;
    for (std::size_t i = 0; i + 1 < pairStart_.size(); ++i)
        for (int p = pairStart_[i]; p < pairStart_[i + 1]; ++p) pairs.emplace_back(static_cast<int>(i), pairJ_[p]);
    return pairs;
}

} // namespace bdem::core
