#pragma once
// The complete state of a Simulation as plain tables: what a stage file must hold so that a run read
// back from it continues bit-identically. Derived data (contact laws, reverse indices, thread splits) is
// not part of it; Simulation::loadState rebuilds them.

#include "bdem/core/Simulation.h"

#include <cstdint>
#include <vector>

namespace bdem::core {

struct State {
    // ---- scalars ------------------------------------------------------------------------------------
    Settings settings;
    double timeStep = 0;
    double timeStepSafety = 0; ///< > 0: automatic step
    std::int64_t stepsAboveCritical = 0;
    double time = 0;
    std::int64_t steps = 0;
    std::int64_t neighbourBuilds = 0;
    double skin = 0;
    bool rebuildPending = false;
    bool prepared = false; ///< the neighbour list below is valid (the run had started)

    std::vector<Material> materials;
    std::vector<Wall> walls;

    // ---- spheres --------------------------------------------------------------------------------------
    std::vector<Vec3> position, velocity, spin, force, torque, positionAtBuild, memberOffset;
    std::vector<double> radius, mass, inverseMass, inverseInertia;
    std::vector<std::int32_t> material, clump, group;
    std::vector<std::uint8_t> dofs;

    // ---- clumps ---------------------------------------------------------------------------------------
    std::vector<Vec3> clumpPosition, clumpVelocity, clumpSpin, clumpAngularMomentum, clumpInertia, clumpForce,
        clumpTorque, clumpExternalForce, clumpExternalTorque;
    std::vector<Quat> clumpOrientation;
    std::vector<double> clumpMass;
    std::vector<std::uint8_t> clumpDofs;
    std::vector<std::int32_t> clumpBegin, clumpEnd;

    // ---- bonds ----------------------------------------------------------------------------------------
    std::vector<Bond> bonds;
    std::vector<BondBreak> breaks;

    // ---- candidate pairs (CSR by the lower index) with their history -------------------------------------
    std::vector<std::int32_t> pairStart, pairJ, pairBond, pairTouching;
    std::vector<Vec3> pairShear, pairForce, pairTorqueJ;
    std::vector<double> pairRootEffectiveMass;

    // ---- wall contacts (CSR by sphere) ---------------------------------------------------------------------
    std::vector<std::int32_t> wallStart, wallContactWall, wallContactFacet;
    std::vector<Vec3> wallContactShear, wallContactForce;

    // ---- energy ledger --------------------------------------------------------------------------------
    bool energyStarted = false;
    /// Close the ledger's balance afresh on loading (set when bodies were removed).
    bool rebaselineEnergy = false;
    double initialEnergy = 0, boundaryWork = 0, energyScale = 0;
    std::int64_t previousKeptAt = -1;
    std::vector<Vec3> previousVelocity, previousSpin, clumpPreviousPosition, clumpPreviousVelocity;
    std::vector<Quat> clumpPreviousOrientation;
    /// per sphere: friction, dashpot, bond break, damping, boundary
    std::vector<double> accFriction, accDashpot, accBondBreak, accDamping, accBoundary;
    std::vector<double> clumpDampingAcc, clumpWorkAcc;
};

/// The state with only the spheres where keep[s] is true. A clump is kept or dropped whole (mixed masks
/// are an error); bonds, contacts and breaks that touch a dropped sphere go, indices are renumbered and
/// the contact history of what stays is kept.
State keepSpheres(const State& state, const std::vector<bool>& keep);

} // namespace bdem::core
