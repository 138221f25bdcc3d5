// Saving and restoring the complete engine state, and removing spheres from a saved state.
#include <stdexcept>
#include "bdem/core/State.h"

#include "bdem/base/Error.h"

#include <algorithm>

namespace bdem::core {

namespace {
template <class T>
void requireSize(const std::vector<T>& v, std::size_t n, const char* table) {
    if (v.size() != n)
        throw InputError(std::string("state: table '") + table + "' has " + std::to_string(v.size()) +
                         " rows where " + std::to_string(n) + " are needed (corrupt or edited state)");
}
void requireIndexIn(std::int64_t index, std::size_t count, const char* what) {
    if (index < 0 || static_cast<std::size_t>(index) >= count)
        throw InputError(std::string("state: ") + what + " index " + std::to_string(index) + " outside [0, " +
                         std::to_string(count) + ") (corrupt or edited state)");
}
} // namespace

State Simulation::saveState() const {
    if (inertiaScaled())
        throw std::logic_error("saveState: the masses are density-scaled; call removeInertiaScaling() first");
    State s;
    s.settings = settings_;
    s.timeStep = dt_;
    s.timeStepSafety = autoSafety_;
    s.stepsAboveCritical = aboveCritical_;
    s.time = time_;
    s.steps = steps_;
    s.neighbourBuilds = builds_;
    s.skin = skin_;
    s.rebuildPending = needsRebuild_;
    s.prepared = ready_;
    s.materials = materials_;
    s.walls = walls_;

    s.position = pos_;
    s.velocity = vel_;
    s.spin = omega_;
    s.force = force_;
    s.torque = torque_;
    s.positionAtBuild = ready_ ? posAtBuild_ : pos_;
    s.memberOffset = memberOffset_;
    s.radius = radius_;
    s.mass = sphereMass_;
    s.inverseMass = invMass_;
    s.inverseInertia = invInertia_;
    s.material = material_;
    s.clump = clumpOf_;
    s.group = group_;
    s.dofs = dofs_;

    s.clumpPosition = clumpPos_;
    s.clumpVelocity = clumpVel_;
    s.clumpSpin = clumpOmega_;
    s.clumpAngularMomentum = clumpAngMom_;
    s.clumpInertia = clumpInertia_;
    s.clumpForce = clumpForce_;
    s.clumpTorque = clumpTorque_;
    s.clumpExternalForce = clumpExtForce_;
    s.clumpExternalTorque = clumpExtTorque_;
    s.clumpOrientation = clumpQuat_;
    s.clumpMass = clumpMass_;
    s.clumpDofs = clumpDofs_;
    s.clumpBegin = clumpBegin_;
    s.clumpEnd = clumpEnd_;

    s.bonds = bonds_;
    s.breaks = breaks_;

    if (ready_) {
        s.pairStart = pairStart_;
        s.pairJ = pairJ_;
        const std::size_t pairs = pairJ_.size();
        s.pairBond.resize(pairs);
        s.pairTouching.resize(pairs);
        s.pairShear.resize(pairs);
        s.pairRootEffectiveMass.resize(pairs);
        for (std::size_t p = 0; p < pairs; ++p) {
            s.pairBond[p] = pairHist_[p].bond;
            s.pairTouching[p] = pairHist_[p].touching;
            s.pairShear[p] = pairHist_[p].shear;
            s.pairRootEffectiveMass[p] = pairHist_[p].rootEffectiveMass;
        }
        s.pairForce = pairForce_;
        s.pairTorqueJ = pairTorqueJ_;
        s.wallStart = wallStart_;
        for (const WallContact& c : wallContacts_) {
            s.wallContactWall.push_back(c.wall);
            s.wallContactFacet.push_back(c.facet);
            s.wallContactShear.push_back(c.shear);
            s.wallContactForce.push_back(c.force);
        }
    }

    s.energyStarted = energyStarted_;
    s.initialEnergy = initialEnergy_;
    s.boundaryWork = boundaryWork_;
    s.energyScale = energyScale_;
    s.previousKeptAt = previousKeptAt_;
    s.previousVelocity = velPrev_;
    s.previousSpin = omegaPrev_;
    s.clumpPreviousPosition = clumpPosPrev_;
    s.clumpPreviousVelocity = clumpVelPrev_;
    s.clumpPreviousOrientation = clumpQuatPrev_;
    for (const EnergyAccumulator& a : energyAcc_) {
        s.accFriction.push_back(a.friction);
        s.accDashpot.push_back(a.dashpot);
        s.accBondBreak.push_back(a.bondBreak);
        s.accDamping.push_back(a.damping);
        s.accBoundary.push_back(a.boundary);
    }
    s.clumpDampingAcc = clumpDampingAcc_;
    s.clumpWorkAcc = clumpWorkAcc_;
    return s;
}

void Simulation::loadState(const State& s) {
    clumpLoads_.clear();
    sphereScale_.clear();
    clumpScale_.clear();
    const std::size_t n = s.radius.size(), nc = s.clumpMass.size();
    for (const auto* v : {&s.position, &s.velocity, &s.spin, &s.force, &s.torque, &s.positionAtBuild, &s.memberOffset})
        requireSize(*v, n, "spheres");
    for (const auto* v : {&s.mass, &s.inverseMass, &s.inverseInertia}) requireSize(*v, n, "spheres");
    for (const auto* v : {&s.material, &s.clump, &s.group}) requireSize(*v, n, "spheres");
    requireSize(s.dofs, n, "spheres");
    for (const auto* v : {&s.clumpPosition, &s.clumpVelocity, &s.clumpSpin, &s.clumpAngularMomentum, &s.clumpInertia,
                          &s.clumpForce, &s.clumpTorque, &s.clumpExternalForce, &s.clumpExternalTorque})
        requireSize(*v, nc, "clumps");
    requireSize(s.clumpOrientation, nc, "clumps");
    requireSize(s.clumpDofs, nc, "clumps");
    requireSize(s.clumpBegin, nc, "clumps");
    requireSize(s.clumpEnd, nc, "clumps");
    requireSize(s.clumpDampingAcc, nc, "clumps");
    requireSize(s.clumpWorkAcc, nc, "clumps");
    for (std::size_t k = 0; k < n; ++k) {
        requireIndexIn(s.material[k], s.materials.size(), "material");
        if (s.clump[k] >= 0) requireIndexIn(s.clump[k], nc, "clump");
    }
    for (std::size_t c = 0; c < nc; ++c) {
        requireIndexIn(s.clumpBegin[c], n, "clump member");
        requireIndexIn(s.clumpEnd[c] - 1, n, "clump member");
    }
    for (const Bond& b : s.bonds) {
        requireIndexIn(b.i, n, "bond sphere");
        requireIndexIn(b.j, n, "bond sphere");
    }
    if (s.prepared) {
        requireSize(s.pairStart, n + 1, "pair rows");
        const std::size_t pairs = s.pairJ.size();
        if (s.pairStart.back() != static_cast<std::int32_t>(pairs))
            throw InputError("state: pair rows and pair table disagree (corrupt or edited state)");
        requireSize(s.pairBond, pairs, "pairs");
        requireSize(s.pairTouching, pairs, "pairs");
        requireSize(s.pairShear, pairs, "pairs");
        requireSize(s.pairForce, pairs, "pairs");
        requireSize(s.pairTorqueJ, pairs, "pairs");
        requireSize(s.pairRootEffectiveMass, pairs, "pairs");
        for (std::int32_t j : s.pairJ) requireIndexIn(j, n, "pair sphere");
        requireSize(s.wallStart, n + 1, "wall contact rows");
        const std::size_t wc = s.wallContactWall.size();
        if (s.wallStart.back() != static_cast<std::int32_t>(wc))
            throw InputError("state: wall contact rows and table disagree (corrupt or edited state)");
        requireSize(s.wallContactFacet, wc, "wall contacts");
        requireSize(s.wallContactShear, wc, "wall contacts");
        requireSize(s.wallContactForce, wc, "wall contacts");
        for (std::int32_t w : s.wallContactWall) requireIndexIn(w, s.walls.size(), "wall");
    }

    *this = Simulation();
    setSettings(s.settings);
    dt_ = s.timeStep;
    autoSafety_ = s.timeStepSafety;
    aboveCritical_ = s.stepsAboveCritical;
    time_ = s.time;
    steps_ = s.steps;
    builds_ = s.neighbourBuilds;
    skin_ = s.skin;
    needsRebuild_ = s.rebuildPending;
    materials_ = s.materials;
    walls_ = s.walls;

    pos_ = s.position;
    vel_ = s.velocity;
    omega_ = s.spin;
    force_ = s.force;
    torque_ = s.torque;
    posAtBuild_ = s.positionAtBuild;
    memberOffset_ = s.memberOffset;
    radius_ = s.radius;
    sphereMass_ = s.mass;
    invMass_ = s.inverseMass;
    invInertia_ = s.inverseInertia;
    material_ = s.material;
    clumpOf_ = s.clump;
    group_ = s.group;
    dofs_ = s.dofs;

    clumpPos_ = s.clumpPosition;
    clumpVel_ = s.clumpVelocity;
    clumpOmega_ = s.clumpSpin;
    clumpAngMom_ = s.clumpAngularMomentum;
    clumpInertia_ = s.clumpInertia;
    clumpForce_ = s.clumpForce;
    clumpTorque_ = s.clumpTorque;
    clumpExtForce_ = s.clumpExternalForce;
    clumpExtTorque_ = s.clumpExternalTorque;
    clumpQuat_ = s.clumpOrientation;
    clumpMass_ = s.clumpMass;
    clumpDofs_ = s.clumpDofs;
    clumpBegin_ = s.clumpBegin;
    clumpEnd_ = s.clumpEnd;

    bonds_ = s.bonds;
    breaks_ = s.breaks;
    for (const BondBreak& b : breaks_) (b.mode == BondState::BrokenShear ? brokenShear_ : brokenTension_)++;
    bondPartners_.assign(n, {});
    for (const Bond& b : bonds_) bondPartners_[b.i].push_back(b.j);
    for (std::size_t k = 0; k < n; ++k)
        if (clumpOf_[k] < 0) freeSpheres_.push_back(static_cast<std::int32_t>(k));

    energyStarted_ = s.energyStarted;
    initialEnergy_ = s.initialEnergy;
    boundaryWork_ = s.boundaryWork;
    energyScale_ = s.energyScale;
    previousKeptAt_ = s.previousKeptAt;
    velPrev_ = s.previousVelocity;
    omegaPrev_ = s.previousSpin;
    clumpPosPrev_ = s.clumpPreviousPosition;
    clumpVelPrev_ = s.clumpPreviousVelocity;
    clumpQuatPrev_ = s.clumpPreviousOrientation;
    energyAcc_.resize(s.accFriction.size());
    for (std::size_t k = 0; k < energyAcc_.size(); ++k)
        energyAcc_[k] = EnergyAccumulator{s.accFriction.at(k), s.accDashpot.at(k), s.accBondBreak.at(k),
                                          s.accDamping.at(k), s.accBoundary.at(k)};
    clumpDampingAcc_ = s.clumpDampingAcc;
    clumpWorkAcc_ = s.clumpWorkAcc;

    rebuildLaws();
    if (!s.prepared) return; // the first step prepares everything, as for a new scene

    pairStart_ = s.pairStart;
    pairJ_ = s.pairJ;
    const std::size_t pairs = pairJ_.size();
    pairHist_.resize(pairs);
    for (std::size_t p = 0; p < pairs; ++p)
        pairHist_[p] = PairHistory{s.pairShear[p], s.pairBond[p], s.pairTouching[p], s.pairRootEffectiveMass[p]};
    pairForce_ = s.pairForce;
    pairTorqueJ_ = s.pairTorqueJ;
    revStart_.assign(n + 1, 0);
    for (std::size_t p = 0; p < pairs; ++p) ++revStart_[pairJ_[p] + 1];
    for (std::size_t k = 0; k < n; ++k) revStart_[k + 1] += revStart_[k];
    revPair_.resize(pairs);
    {
        std::vector<std::int32_t> fill(revStart_.begin(), revStart_.end() - 1);
        for (std::size_t p = 0; p < pairs; ++p) revPair_[fill[pairJ_[p]]++] = static_cast<std::int32_t>(p);
    }
    wallStart_ = s.wallStart;
    wallContacts_.resize(s.wallContactWall.size());
    for (std::size_t k = 0; k < wallContacts_.size(); ++k)
        wallContacts_[k] = WallContact{s.wallContactWall[k], s.wallContactFacet[k], s.wallContactShear[k],
                                       s.wallContactForce[k]};
    balanceWork();
    ready_ = true;
    if (s.rebaselineEnergy) rebaselineEnergy();
}

State keepSpheres(const State& in, const std::vector<bool>& keep) {
    const std::size_t n = in.radius.size();
    if (keep.size() != n) throw InputError("keepSpheres: the mask must have one entry per sphere");
    for (std::size_t c = 0; c < in.clumpMass.size(); ++c)
        for (int k = in.clumpBegin[c] + 1; k < in.clumpEnd[c]; ++k)
            if (keep[k] != keep[in.clumpBegin[c]])
                throw InputError("keepSpheres: clump " + std::to_string(c) + " would be split; keep or drop it whole");

    std::vector<std::int32_t> newIndex(n, -1);
    std::int32_t kept = 0;
    for (std::size_t k = 0; k < n; ++k)
        if (keep[k]) newIndex[k] = kept++;

    State out = in;
    auto filter = [&](auto& column, const auto& source) {
        column.clear();
        for (std::size_t k = 0; k < n; ++k)
            if (keep[k]) column.push_back(source[k]);
    };
    filter(out.position, in.position);
    filter(out.velocity, in.velocity);
    filter(out.spin, in.spin);
    filter(out.force, in.force);
    filter(out.torque, in.torque);
    filter(out.positionAtBuild, in.positionAtBuild);
    filter(out.memberOffset, in.memberOffset);
    filter(out.radius, in.radius);
    filter(out.mass, in.mass);
    filter(out.inverseMass, in.inverseMass);
    filter(out.inverseInertia, in.inverseInertia);
    filter(out.material, in.material);
    filter(out.group, in.group);
    filter(out.dofs, in.dofs);
    if (!in.previousVelocity.empty()) filter(out.previousVelocity, in.previousVelocity);
    if (!in.previousSpin.empty()) filter(out.previousSpin, in.previousSpin);
    if (!in.accFriction.empty()) {
        filter(out.accFriction, in.accFriction);
        filter(out.accDashpot, in.accDashpot);
        filter(out.accBondBreak, in.accBondBreak);
        filter(out.accDamping, in.accDamping);
        filter(out.accBoundary, in.accBoundary);
    }

    // clumps
    std::vector<std::int32_t> newClump(in.clumpMass.size(), -1);
    std::int32_t keptClumps = 0;
    for (std::size_t c = 0; c < in.clumpMass.size(); ++c)
        if (keep[in.clumpBegin[c]]) newClump[c] = keptClumps++;
    auto filterClumps = [&](auto& column, const auto& source) {
        if (source.empty()) return;
        column.clear();
        for (std::size_t c = 0; c < in.clumpMass.size(); ++c)
            if (newClump[c] >= 0) column.push_back(source[c]);
    };
    filterClumps(out.clumpPosition, in.clumpPosition);
    filterClumps(out.clumpVelocity, in.clumpVelocity);
    filterClumps(out.clumpSpin, in.clumpSpin);
    filterClumps(out.clumpAngularMomentum, in.clumpAngularMomentum);
    filterClumps(out.clumpInertia, in.clumpInertia);
    filterClumps(out.clumpForce, in.clumpForce);
    filterClumps(out.clumpTorque, in.clumpTorque);
    filterClumps(out.clumpExternalForce, in.clumpExternalForce);
    filterClumps(out.clumpExternalTorque, in.clumpExternalTorque);
    filterClumps(out.clumpOrientation, in.clumpOrientation);
    filterClumps(out.clumpMass, in.clumpMass);
    filterClumps(out.clumpDofs, in.clumpDofs);
    filterClumps(out.clumpDampingAcc, in.clumpDampingAcc);
    filterClumps(out.clumpWorkAcc, in.clumpWorkAcc);
    filterClumps(out.clumpPreviousPosition, in.clumpPreviousPosition);
    filterClumps(out.clumpPreviousVelocity, in.clumpPreviousVelocity);
    filterClumps(out.clumpPreviousOrientation, in.clumpPreviousOrientation);
    out.clumpBegin.clear();
    out.clumpEnd.clear();
    for (std::size_t c = 0; c < in.clumpMass.size(); ++c)
        if (newClump[c] >= 0) {
            out.clumpBegin.push_back(newIndex[in.clumpBegin[c]]);
            out.clumpEnd.push_back(newIndex[in.clumpEnd[c] - 1] + 1);
        }
    out.clump.clear();
    for (std::size_t k = 0; k < n; ++k)
        if (keep[k]) out.clump.push_back(in.clump[k] >= 0 ? newClump[in.clump[k]] : -1);

    // bonds and their break records
    std::vector<std::int32_t> newBond(in.bonds.size(), -1);
    out.bonds.clear();
    for (std::size_t b = 0; b < in.bonds.size(); ++b) {
        const Bond& bond = in.bonds[b];
        if (!keep[bond.i] || !keep[bond.j]) continue;
        newBond[b] = static_cast<std::int32_t>(out.bonds.size());
        Bond moved = bond;
        moved.i = newIndex[bond.i];
        moved.j = newIndex[bond.j];
        out.bonds.push_back(moved);
    }
    out.breaks.clear();
    for (const BondBreak& record : in.breaks) {
        if (record.bond < 0 || newBond[record.bond] < 0) continue;
        BondBreak moved = record;
        moved.bond = newBond[record.bond];
        moved.sphereI = newIndex[record.sphereI];
        moved.sphereJ = newIndex[record.sphereJ];
        out.breaks.push_back(moved);
    }

    // What left took its energy with it: the ledger starts afresh from what stays.
    if (in.prepared) out.rebaselineEnergy = true;
    else out.energyStarted = false;

    // candidate pairs and wall contacts keep their history
    if (in.prepared) {
        out.pairStart.assign(1, 0);
        out.pairJ.clear();
        out.pairBond.clear();
        out.pairTouching.clear();
        out.pairShear.clear();
        out.pairForce.clear();
        out.pairTorqueJ.clear();
        out.pairRootEffectiveMass.clear();
        out.wallStart.assign(1, 0);
        out.wallContactWall.clear();
        out.wallContactFacet.clear();
        out.wallContactShear.clear();
        out.wallContactForce.clear();
        for (std::size_t i = 0; i < n; ++i) {
            if (!keep[i]) continue;
            for (int p = in.pairStart[i]; p < in.pairStart[i + 1]; ++p) {
                if (!keep[in.pairJ[p]]) continue;
                out.pairJ.push_back(newIndex[in.pairJ[p]]);
                out.pairBond.push_back(in.pairBond[p] >= 0 ? newBond[in.pairBond[p]] : -1);
                out.pairTouching.push_back(in.pairTouching[p]);
                out.pairShear.push_back(in.pairShear[p]);
                out.pairForce.push_back(in.pairForce[p]);
                out.pairTorqueJ.push_back(in.pairTorqueJ[p]);
                out.pairRootEffectiveMass.push_back(in.pairRootEffectiveMass[p]);
            }
            out.pairStart.push_back(static_cast<std::int32_t>(out.pairJ.size()));
            for (int k = in.wallStart[i]; k < in.wallStart[i + 1]; ++k) {
                out.wallContactWall.push_back(in.wallContactWall[k]);
                out.wallContactFacet.push_back(in.wallContactFacet[k]);
                out.wallContactShear.push_back(in.wallContactShear[k]);
                out.wallContactForce.push_back(in.wallContactForce[k]);
            }
            out.wallStart.push_back(static_cast<std::int32_t>(out.wallContactWall.size()));
        }
    }
    return out;
}

} // namespace bdem::core
