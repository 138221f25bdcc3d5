// Scene construction, control and state access of the engine. The step itself is in Step.cpp, the
// neighbour search in Neighbours.cpp, the time step in TimeStep.cpp, the ledger in EnergyLedger.cpp, the
// equilibrium measures in Equilibrium.cpp and the guards in Guards.cpp.
#include "bdem/core/Simulation.h"

#include "bdem/base/Error.h"

#include <algorithm>
#include <bit>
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
    requireInRange(s.periodicAxis, -1, 2, true, true, where, "periodicAxis");
    requireInRange(static_cast<int>(s.stepLimit), 0, 1, true, true, where, "stepLimit");
    const bool limitChanged = s.stepLimit != st_.settings.stepLimit;
    if (s.periodic()) {
        requireInRange(s.periodicOrigin, -1e12, 1e12, true, true, where, "periodicOrigin");
        requirePositive(s.periodicLength, where, "periodicLength");
    }
    requireInRange(s.mirrorPlanes, 0, 63, true, true, where, "mirrorPlanes");
    for (int axis = 0; axis < 3; ++axis) {
        const bool lower = s.mirrorPlanes & (1 << axis), upper = s.mirrorPlanes & (1 << (axis + 3));
        const std::string name = std::string(1, "xyz"[axis]);
        if ((lower || upper) && axis == s.periodicAxis)
            throw InputError(where, "mirrorPlanes", std::to_string(s.mirrorPlanes),
                             "no plane across the periodic axis " + name + ": two mirror planes on one axis stand for a period");
        if (lower) requireInRange(s.mirrorLower[axis], -1e12, 1e12, true, true, where, "mirrorLower." + name);
        if (upper) requireInRange(s.mirrorUpper[axis], -1e12, 1e12, true, true, where, "mirrorUpper." + name);
        if (lower && upper && !(s.mirrorUpper[axis] > s.mirrorLower[axis]))
            throw InputError(where, "mirrorUpper." + name, formatNumber(s.mirrorUpper[axis]),
                             "(" + formatNumber(s.mirrorLower[axis]) + ", inf): above the lower mirror plane");
    }
    if (s.periodicAxis != st_.settings.periodicAxis || s.periodicOrigin != st_.settings.periodicOrigin ||
        s.periodicLength != st_.settings.periodicLength || s.mirrorPlanes != st_.settings.mirrorPlanes ||
        s.mirrorLower != st_.settings.mirrorLower || s.mirrorUpper != st_.settings.mirrorUpper)
        ready_ = false;
    if (s.neighbourSkin != st_.settings.neighbourSkin || s.stiffnessConvention != st_.settings.stiffnessConvention)
        ready_ = false;
    const bool gravityChanged = s.gravity != st_.settings.gravity;
    const bool threadsChanged = s.threads != st_.settings.threads;
    if (s.trackEnergy && !st_.settings.trackEnergy) ready_ = false; // allocate the ledger's arrays
    st_.settings = s;
    lawsDirty_ = true;
    if (gravityChanged && st_.energyStarted && ready_) rebaselineEnergy();
    if (threadsChanged && ready_) balanceWork();
    if (limitChanged && ready_ && st_.timeStepSafety > 0) refreshTimeStep();
}

int Simulation::addMaterial(const Material& material) {
    material.validate();
    st_.materials.push_back(material);
    lawsDirty_ = true;
    return static_cast<int>(st_.materials.size() - 1);
}

int Simulation::addSphere(const Vec3& position, double radius, int material, const Vec3& velocity, int group) {
    requirePositive(radius, "sphere", "radius");
    requireFinite(position, "sphere", "position");
    requireFinite(velocity, "sphere", "velocity");
    requireIndex(static_cast<std::size_t>(material), st_.materials.size(), "material");
    const double mass = st_.materials[material].density * 4.0 / 3.0 * std::numbers::pi * radius * radius * radius;
    appendRow(st_, Table::Spheres);
    const std::size_t s = st_.radius.size() - 1;
    st_.position[s] = position;
    st_.positionAtBuild[s] = position;
    st_.velocity[s] = velocity;
    st_.radius[s] = radius;
    st_.mass[s] = mass;
    st_.inverseMass[s] = 1.0 / mass;
    st_.inverseInertia[s] = 1.0 / (0.4 * mass * radius * radius);
    st_.material[s] = material;
    st_.clump[s] = -1;
    st_.group[s] = group;
    st_.dofs[s] = FreeDofs;
    bondPartners_.emplace_back();
    freeSpheres_.push_back(static_cast<std::int32_t>(st_.radius.size() - 1));
    bodiesAdded();
    return static_cast<int>(st_.radius.size() - 1);
}

int Simulation::addClump(const std::vector<Vec3>& centres, const std::vector<double>& radii, int material,
                         const MassProperties* solid, int group) {
    if (centres.empty() || centres.size() != radii.size())
        throw InputError("clump: need at least one member and one radius per member centre");
    requireIndex(static_cast<std::size_t>(material), st_.materials.size(), "material");
    for (std::size_t k = 0; k < centres.size(); ++k) {
        requirePositive(radii[k], "clump member", "radius");
        requireFinite(centres[k], "clump member", "position");
    }
    const MassProperties props =
        solid ? *solid : sphereUnionMassProperties(centres, radii, st_.materials[material].density);
    requirePositive(props.mass, "clump", "mass");
    const PrincipalAxes principal = principalAxes(props.inertia);
    for (int k = 0; k < 3; ++k) requirePositive(principal.moments[k], "clump", "principal inertia");

    const int c = static_cast<int>(st_.clumpMass.size());
    const auto firstMember = static_cast<std::int32_t>(st_.radius.size());
    const Mat3 toBody = principal.axes.transpose();
    for (std::size_t k = 0; k < centres.size(); ++k) {
        appendRow(st_, Table::Spheres);
        const std::size_t s = st_.radius.size() - 1;
        st_.position[s] = centres[k];
        st_.positionAtBuild[s] = centres[k];
        st_.radius[s] = radii[k];
        st_.mass[s] = props.mass; // the body's mass: used for effective masses at contacts
        st_.material[s] = material;
        st_.clump[s] = c;
        st_.group[s] = group;
        st_.dofs[s] = FreeDofs;
        st_.memberOffset[s] = toBody * (centres[k] - props.centroid);
        bondPartners_.emplace_back();
    }
    appendRow(st_, Table::Clumps);
    st_.clumpBegin[c] = firstMember;
    st_.clumpEnd[c] = static_cast<std::int32_t>(st_.radius.size());
    st_.clumpPosition[c] = props.centroid;
    st_.clumpInertia[c] = principal.moments;
    st_.clumpOrientation[c] = Quat(principal.axes).normalized();
    st_.clumpMass[c] = props.mass;
    st_.clumpDofs[c] = FreeDofs;
    bodiesAdded();
    return c;
}

int Simulation::addBond(int i, int j, const BondStrength& strength) {
    requireIndex(static_cast<std::size_t>(i), st_.radius.size(), "bond sphere");
    requireIndex(static_cast<std::size_t>(j), st_.radius.size(), "bond sphere");
    requirePositive(strength.normal, "bond", "normalStrength");
    requirePositive(strength.shear, "bond", "shearStrength");
    if (i == j) throw InputError("bond: a sphere cannot be bonded to itself (sphere " + std::to_string(i) + ")");
    if (st_.clump[i] >= 0 && st_.clump[i] == st_.clump[j])
        throw InputError("bond: spheres " + std::to_string(i) + " and " + std::to_string(j) +
                         " are members of one clump, which is already rigid");
    if (i > j) std::swap(i, j);
    const double gap = nearestImage(st_.position[j] - st_.position[i]).norm() - st_.radius[i] - st_.radius[j];
    if (std::abs(gap) > 1e-6 * std::min(st_.radius[i], st_.radius[j]))
        throw InputError("bond: spheres " + std::to_string(i) + " and " + std::to_string(j) +
                         " are not touching (gap " + formatNumber(gap) + " m); bonds join tangent spheres");
    Bond bond;
    bond.i = i;
    bond.j = j;
    bond.strength = strength;
    st_.bonds.push_back(bond);
    bondPartners_[i].push_back(j);
    ready_ = false;
    return static_cast<int>(st_.bonds.size() - 1);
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
    st_.walls.push_back(wall);
    lawsDirty_ = true;
    bodiesAdded();
    return static_cast<int>(st_.walls.size() - 1);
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
    st_.walls.push_back(wall);
    lawsDirty_ = true;
    bodiesAdded();
    return static_cast<int>(st_.walls.size() - 1);
}

void Simulation::setWallVelocity(int w, const Vec3& velocity) {
    requireIndex(static_cast<std::size_t>(w), st_.walls.size(), "wall");
    requireFinite(velocity, "wall '" + st_.walls[w].name + "'", "velocity");
    st_.walls[w].velocity = velocity;
}

void Simulation::setWallServo(int w, const Vec3& axis, double targetForce, double gain, double maxSpeed) {
    requireIndex(static_cast<std::size_t>(w), st_.walls.size(), "wall");
    const std::string where = "wall '" + st_.walls[w].name + "' servo";
    if (!(axis.norm() > 0)) throw InputError(where, "axis", "zero vector", "a non-zero vector");
    requirePositive(gain, where, "gain");
    requirePositive(maxSpeed, where, "maxSpeed");
    Wall& wall = st_.walls[w];
    wall.servo = true;
    wall.servoAxis = axis.normalized();
    wall.servoTargetForce = targetForce;
    wall.servoGain = gain;
    wall.servoMaxSpeed = maxSpeed;
}

void Simulation::clearWallServo(int w) {
    requireIndex(static_cast<std::size_t>(w), st_.walls.size(), "wall");
    st_.walls[w].servo = false;
}

void Simulation::setSphereVelocity(int s, const Vec3& velocity, const Vec3& angularVelocity) {
    requireIndex(static_cast<std::size_t>(s), st_.radius.size(), "sphere");
    if (st_.clump[s] >= 0) throw InputError("sphere " + std::to_string(s) + " is a clump member: set the clump's velocity");
    // A velocity set by hand is energy put in from outside: book it so the balance still closes.
    const double before = freeKineticEnergyOfSphere(s);
    st_.velocity[s] = velocity;
    st_.spin[s] = angularVelocity;
    if (st_.previousVelocity.size() == st_.radius.size()) {
        st_.previousVelocity[s] = velocity;
        st_.previousSpin[s] = angularVelocity;
    }
    if (st_.energyStarted) st_.boundaryWork += freeKineticEnergyOfSphere(s) - before;
    forgetFrozenSpheres(); // classified again at the next rebuild
}

double Simulation::freeKineticEnergyOfSphere(int s) const {
    const bool shadow = st_.previousVelocity.size() == st_.radius.size() && (st_.previousKeptAt == st_.steps || st_.steps == 0);
    const Vec3& v = st_.velocity[s];
    const Vec3& w = st_.spin[s];
    const Vec3& vOld = shadow ? st_.previousVelocity[s] : v;
    const Vec3& wOld = shadow ? st_.previousSpin[s] : w;
    double energy = 0;
    for (int k = 0; k < 3; ++k)
        if (!(st_.dofs[s] & (1u << k))) energy += 0.5 * st_.mass[s] * vOld[k] * v[k];
    if (!(st_.dofs[s] & FixRotation)) energy += 0.5 / st_.inverseInertia[s] * wOld.dot(w);
    return energy;
}

double Simulation::freeKineticEnergyOfClump(int c) const {
    const bool shadow = st_.clumpPreviousVelocity.size() == st_.clumpMass.size() && (st_.previousKeptAt == st_.steps || st_.steps == 0);
    const Vec3& v = st_.clumpVelocity[c];
    const Vec3& vOld = shadow ? st_.clumpPreviousVelocity[c] : v;
    double energy = 0;
    for (int k = 0; k < 3; ++k)
        if (!(st_.clumpDofs[c] & (1u << k))) energy += 0.5 * st_.clumpMass[c] * vOld[k] * v[k];
    if (!(st_.clumpDofs[c] & FixRotation)) {
        const Vec3 pi = st_.clumpOrientation[c].toRotationMatrix().transpose() * st_.clumpAngularMomentum[c];
        energy += 0.5 * pi.cwiseProduct(pi).cwiseQuotient(st_.clumpInertia[c]).sum();
    }
    return energy;
}

void Simulation::bodiesAdded() {
    ready_ = false;
    // a body added after the ledger started brings energy the balance never saw: at the next step it
    // is closed afresh, as after a change of gravity, or the guard would take that energy for an
    // unstable step
    if (st_.energyStarted) st_.rebaselineEnergy = true;
}

void Simulation::rebaselineEnergy() {
    if (!st_.energyStarted) return;
    const EnergyLedger e = energy();
    st_.initialEnergy += e.residual();
    st_.energyScale = 0;
}

void Simulation::setSphereDofs(int s, unsigned mask) {
    requireIndex(static_cast<std::size_t>(s), st_.radius.size(), "sphere");
    st_.dofs[s] = static_cast<std::uint8_t>(mask & FixAll);
    forgetFrozenSpheres();
}

void Simulation::setClumpVelocity(int c, const Vec3& velocity, const Vec3& angularVelocity) {
    requireIndex(static_cast<std::size_t>(c), st_.clumpMass.size(), "clump");
    const double before = freeKineticEnergyOfClump(c);
    st_.clumpVelocity[c] = velocity;
    if (st_.clumpPreviousVelocity.size() == st_.clumpMass.size()) st_.clumpPreviousVelocity[c] = velocity;
    replaceClumpSpin(c, angularVelocity, before);
}

void Simulation::replaceClumpSpin(int c, const Vec3& angularVelocity, double kineticEnergyBefore) {
    st_.clumpSpin[c] = angularVelocity;
    const Mat3 rotation = st_.clumpOrientation[c].toRotationMatrix();
    const Vec3 omegaBody = rotation.transpose() * angularVelocity;
    st_.clumpAngularMomentum[c] = rotation * st_.clumpInertia[c].cwiseProduct(omegaBody);
    placeClumpMembers(c);
    if (st_.energyStarted) st_.boundaryWork += freeKineticEnergyOfClump(c) - kineticEnergyBefore;
}

void Simulation::setClumpDofs(int c, unsigned mask) {
    requireIndex(static_cast<std::size_t>(c), st_.clumpMass.size(), "clump");
    const unsigned held = heldRotationAxes(mask);
    if (std::popcount(held) == 1)
        throw InputError("engine", "clump " + std::to_string(c) + " dofs", std::to_string(mask),
                         "hold the rotation about two world axes or about none");
    const double before = freeKineticEnergyOfClump(c);
    st_.clumpDofs[c] = static_cast<std::uint8_t>(mask & AllDofBits);
    if (held == 0 || (mask & FixRotation)) return;
    Vec3 spin = st_.clumpSpin[c];
    for (int k = 0; k < 3; ++k)
        if (held & (1u << k)) spin[k] = 0;
    replaceClumpSpin(c, spin, before);
}

unsigned Simulation::clumpFreeRotationAxes(std::size_t c) const {
    const unsigned cut = st_.clumpMirrorCut[c], cutAxes = (cut | (cut >> 3)) & 7u;
    unsigned axes = 7u & ~heldRotationAxes(st_.clumpDofs[c]);
    // the symmetric body keeps only the rotation about a single cut plane's normal
    if (cutAxes) axes &= std::popcount(cutAxes) == 1 ? cutAxes : 0u;
    return axes;
}

void Simulation::setClumpMirrorCut(int c, unsigned planes) {
    requireIndex(static_cast<std::size_t>(c), st_.clumpMass.size(), "clump");
    requireInRange(static_cast<int>(planes), 0, 63, true, true, "clump", "mirrorCut");
    const unsigned before = st_.clumpMirrorCut[c];
    st_.clumpMirrorCut[c] = static_cast<std::uint8_t>(planes);
    // A member's mass stands for its body at a contact (effective mass of a dashpot): the whole body,
    // of which the clump is one part in 2^(planes).
    const double scale = std::ldexp(1.0, std::popcount(planes) - std::popcount(before));
    for (int s = st_.clumpBegin[c]; s < st_.clumpEnd[c]; ++s) st_.mass[s] *= scale;
    ready_ = false;
}

void Simulation::setClumpExternalLoad(int c, const Vec3& force, const Vec3& torque) {
    requireIndex(static_cast<std::size_t>(c), st_.clumpMass.size(), "clump");
    requireFinite(force, "clump load", "force");
    requireFinite(torque, "clump load", "torque");
    st_.clumpExternalForce[c] = force;
    st_.clumpExternalTorque[c] = torque;
}

void Simulation::setClumpLoad(int c, ClumpLoad load) {
    requireIndex(static_cast<std::size_t>(c), st_.clumpMass.size(), "clump");
    for (auto& entry : clumpLoads_)
        if (entry.first == c) {
            entry.second = std::move(load);
            return;
        }
    clumpLoads_.emplace_back(c, std::move(load));
}

void Simulation::placeClumpMembers(int c) {
    const Mat3 rotation = st_.clumpOrientation[c].toRotationMatrix();
    for (int s = st_.clumpBegin[c]; s < st_.clumpEnd[c]; ++s) {
        const Vec3 arm = rotation * st_.memberOffset[s];
        st_.position[s] = st_.clumpPosition[c] + arm;
        st_.velocity[s] = st_.clumpVelocity[c] + st_.clumpSpin[c].cross(arm);
        st_.spin[s] = st_.clumpSpin[c];
    }
}

void Simulation::rebuildLaws() {
    const std::size_t m = st_.materials.size();
    pairLaw_.assign(m * m, ContactLaw{});
    anyDashpot_ = false;
    for (std::size_t a = 0; a < m; ++a)
        for (std::size_t b = 0; b < m; ++b) {
            pairLaw_[a * m + b] = combine(st_.materials[a], st_.materials[b], st_.settings.stiffnessConvention);
            anyDashpot_ |= pairLaw_[a * m + b].zetaNormal > 0 || pairLaw_[a * m + b].zetaShear > 0;
        }
    wallLaw_.assign(st_.walls.size() * m, ContactLaw{});
    for (std::size_t w = 0; w < st_.walls.size(); ++w)
        for (std::size_t a = 0; a < m; ++a) {
            wallLaw_[w * m + a] = combine(st_.materials[a], st_.walls[w].material, st_.settings.stiffnessConvention);
            anyDashpot_ |= wallLaw_[w * m + a].zetaNormal > 0 || wallLaw_[w * m + a].zetaShear > 0;
        }
    lawsDirty_ = false;
    // their pairs' forces under the new laws: one pass writes them, carried ones too
    frozenPairsEvaluated_ = false;
    for (std::uint8_t& f : frozen_) f = std::min<std::uint8_t>(f, 1);
}

std::int64_t Simulation::periodicImage(const Vec3& x) const { return st_.settings.imageOf(x); }

Vec3 Simulation::wrappedPosition(const Vec3& x) const { return st_.settings.wrapped(x); }

Vec3 Simulation::nearestImage(Vec3 d) const { return st_.settings.nearestImage(d); }

void Simulation::ensureReady() {
    if (lawsDirty_) rebuildLaws();
    if (ready_) return;
    if (st_.settings.periodic()) {
        // a plane across the periodic axis would cut the scene that repeats along it
        const int axis = st_.settings.periodicAxis;
        for (const Wall& wall : st_.walls)
            if (wall.kind == WallKind::Plane && std::abs(wall.normal[axis]) > 1e-12)
                throw InputError("wall '" + wall.name + "': a plane wall with a normal along the periodic axis " +
                                 std::string(1, "xyz"[axis]) +
                                 " cuts the repeating scene; drop it or the periodic axis");
    }
    if (st_.settings.mirrored()) checkMirrorScene();
    shrinkToFit(st_); // the scene is complete until it next changes: its columns need no room to grow
    if (st_.skin <= 0 || st_.settings.neighbourSkin > 0) {
        double meanRadius = 0;
        for (double r : st_.radius) meanRadius += r;
        meanRadius = st_.radius.empty() ? 0.0 : meanRadius / static_cast<double>(st_.radius.size());
        st_.skin = st_.settings.neighbourSkin > 0 ? st_.settings.neighbourSkin : 0.2 * meanRadius;
    }
    rowWritten_.assign(st_.radius.size(), 0);
    freeSpheres_.clear();
    for (std::size_t s = 0; s < st_.radius.size(); ++s)
        if (st_.clump[s] < 0) freeSpheres_.push_back(static_cast<std::int32_t>(s));
    for (std::size_t c = 0; c < st_.clumpMass.size(); ++c) placeClumpMembers(static_cast<int>(c));
    if (st_.settings.trackEnergy) {
        for (auto* column : {&st_.accFriction, &st_.accDashpot, &st_.accBondBreak, &st_.accDamping, &st_.accBoundary})
            column->resize(st_.radius.size(), 0.0);
        // before the first step the previous state is the current one
        st_.previousVelocity.resize(st_.radius.size());
        st_.previousSpin.resize(st_.radius.size());
        for (std::size_t s = 0; s < st_.radius.size(); ++s) {
            st_.previousVelocity[s] = st_.velocity[s];
            st_.previousSpin[s] = st_.spin[s];
        }
        st_.clumpPreviousPosition = st_.clumpPosition;
        st_.clumpPreviousVelocity = st_.clumpVelocity;
        st_.clumpPreviousOrientation = st_.clumpOrientation;
        for (Wall& wall : st_.walls) wall.lastMove.setZero();
    }
    forgetFrozenSpheres(); // a changed scene (bodies, bonds, planes, skin) is searched whole
    buildNeighbours();
    ready_ = true;
    if (!st_.energyStarted) {
        // the ledger starts here: nothing has been exchanged yet, whatever a restored state carried
        st_.energyStarted = true;
        st_.boundaryWork = 0;
        st_.energyScale = 0;
        for (auto* column : {&st_.accFriction, &st_.accDashpot, &st_.accBondBreak, &st_.accDamping, &st_.accBoundary})
            std::fill(column->begin(), column->end(), 0.0);
        std::fill(st_.clumpDampingAcc.begin(), st_.clumpDampingAcc.end(), 0.0);
        std::fill(st_.clumpWorkAcc.begin(), st_.clumpWorkAcc.end(), 0.0);
        st_.initialEnergy = 0;
        st_.initialEnergy = energy().mechanical();
    } else if (st_.rebaselineEnergy) {
        st_.rebaselineEnergy = false;
        rebaselineEnergy();
    }
}

void Simulation::checkMirrorScene() const {
    const Settings& settings = st_.settings;
    for (std::size_t c = 0; c < st_.clumpMass.size(); ++c)
        if (st_.clumpMirrorCut[c] & ~static_cast<unsigned>(settings.mirrorPlanes))
            throw InputError("engine", "clump " + std::to_string(c) + " mirrorCut", std::to_string(st_.clumpMirrorCut[c]),
                             "a subset of the mirror planes (" + std::to_string(settings.mirrorPlanes) + ")");
    // the model lies between its mirror planes: a sphere centre beyond one would meet itself twice
    for (std::size_t s = 0; s < st_.radius.size(); ++s)
        for (int bit = 0; bit < 6; ++bit) {
            if (!(settings.mirrorPlanes & (1 << bit))) continue;
            const int axis = bit % 3;
            const double beyond = bit < 3 ? settings.mirrorLower[axis] - st_.position[s][axis]
                                          : st_.position[s][axis] - settings.mirrorUpper[axis];
            if (beyond > 0)
                throw InputError("engine", "sphere " + std::to_string(s) + " position." + std::string(1, "xyz"[axis]),
                                 formatNumber(st_.position[s][axis]),
                                 std::string("the model's side of the ") + (bit < 3 ? "lower" : "upper") +
                                     " mirror plane at " + formatNumber(settings.mirrorPlane(bit)));
        }
    // a bond across a plane would need its image on the other side: clusters are kept whole
    // (the tools refuse a plane that cuts one), so there is nothing to check here
}

void Simulation::setTimeStep(double dt, bool allowAboveCritical) {
    requirePositive(dt, "engine", "timeStep");
    ensureReady();
    const double critical = allowAboveCritical ? INFINITY : limitingTimeStep();
    if (dt > critical)
        throw InputError("engine", "timeStep", formatNumber(dt),
                         "(0, " + formatNumber(critical) +
                             "]: the critical step of the current contacts and bonds; lower the step or the "
                             "safety factor");
    st_.timeStep = dt;
    st_.timeStepSafety = 0;
}

void Simulation::setAutomaticTimeStep(double safety) {
    requireInRange(safety, 0.0, 1.0, false, true, "engine", "timeStepSafety");
    st_.timeStepSafety = safety;
    ensureReady();
    refreshTimeStep();
}

double Simulation::singleContactTimeStep() const {
    // One contact of the stiffest law against an immovable partner, on the lightest sphere body:
    // lambda = max(kn / m, ks (1/m + r^2/I)) with I = 0.4 m r^2.
    double largest = 0;
    for (std::size_t s = 0; s < st_.radius.size(); ++s) {
        const double invM = st_.clump[s] >= 0 ? 1.0 / st_.clumpMass[st_.clump[s]] : st_.inverseMass[s];
        for (const ContactLaw& law : pairLaw_) largest = std::max(largest, std::max(law.kn, 3.5 * law.ks) * invM);
        for (const ContactLaw& law : wallLaw_) largest = std::max(largest, std::max(law.kn, 3.5 * law.ks) * invM);
    }
    return largest > 0 ? 2.0 / std::sqrt(largest) : INFINITY;
}

void Simulation::refreshTimeStep() {
    const double critical = limitingTimeStep();
    if (st_.timeStepSafety > 0) {
        st_.timeStep = st_.timeStepSafety * (std::isfinite(critical) ? critical : singleContactTimeStep());
    } else if (st_.timeStep > critical) {
        ++st_.stepsAboveCritical;
    }
}

bool Simulation::pairShearForce(int i, int j, Vec3& shear) const {
    if (i > j) std::swap(i, j);
    if (st_.pairStart.empty()) return false;
    const auto begin = st_.pairJ.begin() + st_.pairStart[i], end = st_.pairJ.begin() + st_.pairStart[i + 1];
    const auto it = std::lower_bound(begin, end, j);
    if (it == end || *it != j) return false;
    shear = st_.pairShear[static_cast<std::size_t>(it - st_.pairJ.begin())];
    return true;
}

Vec3 Simulation::pairForce(int i, int j) const {
    const bool swapped = i > j;
    if (swapped) std::swap(i, j);
    if (st_.pairStart.empty()) return Vec3::Zero();
    const auto begin = st_.pairJ.begin() + st_.pairStart[i], end = st_.pairJ.begin() + st_.pairStart[i + 1];
    const auto it = std::lower_bound(begin, end, j);
    if (it == end || *it != j) return Vec3::Zero();
    const Vec3 f = st_.pairForce[static_cast<std::size_t>(it - st_.pairJ.begin())];
    return swapped ? Vec3(-f) : f;
}

std::vector<Simulation::ImageContact> Simulation::imageContacts() const {
    std::vector<ImageContact> out;
    for (std::size_t k = 0; k < st_.mirrorI.size(); ++k)
        if (st_.mirrorTouching[k] && st_.mirrorForce[k].squaredNorm() > 0)
            out.push_back({st_.mirrorI[k], st_.mirrorJ[k], MirrorImage(st_.settings, st_.mirrorImage[k]), st_.mirrorForce[k]});
    return out;
}

std::vector<std::pair<int, int>> Simulation::candidatePairs() const {
    std::vector<std::pair<int, int>> pairs;
    if (st_.pairStart.empty()) return pairs;
    for (std::size_t i = 0; i + 1 < st_.pairStart.size(); ++i)
        for (int p = st_.pairStart[i]; p < st_.pairStart[i + 1]; ++p) pairs.emplace_back(static_cast<int>(i), st_.pairJ[p]);
    return pairs;
}

} // namespace bdem::core
