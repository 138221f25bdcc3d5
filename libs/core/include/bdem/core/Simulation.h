#pragma once
// The DEM engine: spheres, bonded clusters, rigid clumps, walls; linear contact with Coulomb friction,
// contact bonds, local damping, central-difference integration, linked-cell Verlet neighbour lists.
//
// Determinism: every force is computed once per contact and gathered per body in a fixed order (pairs
// sorted by (i, j); each body sums its own row, then its column), so the state after any number of steps
// is bit-identical for any thread count. No atomics are used in the step.

#include "bdem/core/Material.h"
#include "bdem/core/MassProperties.h"
#include "bdem/core/Types.h"

#include <array>
#include <cstdint>
#include <functional>
#include <limits>
#include <string>
#include <vector>

namespace bdem::core {

struct State;

enum class BondState : std::uint8_t { Intact = 0, BrokenTension = 1, BrokenShear = 2 };

/// A contact bond between two spheres (normally members of one cluster).
struct Bond {
    std::int32_t i = -1, j = -1; ///< sphere indices, i < j
    BondStrength strength;
    BondState state = BondState::Intact;
};

/// What the engine records when a bond fails.
struct BondBreak {
    double time = 0;          ///< simulated time [s]
    std::int64_t step = 0;    ///< step index
    std::int32_t bond = -1;   ///< index into bonds()
    std::int32_t sphereI = -1, sphereJ = -1;
    std::int32_t group = -1;  ///< group (cluster) id of sphere i
    BondState mode = BondState::BrokenTension;
    Vec3 position = Vec3::Zero(); ///< contact point [m]
    double normalForce = 0;  ///< normal force at failure, tension negative [N]
    double shearForce = 0;   ///< shear force magnitude at failure [N]
};

enum class WallKind : std::uint8_t { Plane, Mesh };

/// A wall: an infinite one-sided plane or a set of triangle facets, moving rigidly by translation.
struct Wall {
    WallKind kind = WallKind::Plane;
    std::string name;
    Vec3 point = Vec3::Zero();  ///< plane: a point on it
    Vec3 normal = Vec3::UnitZ(); ///< plane: unit normal pointing to the side where spheres are
    std::vector<std::array<Vec3, 3>> facets; ///< mesh: triangles
    WallMaterial material;
    Vec3 velocity = Vec3::Zero(); ///< prescribed translation velocity [m/s]
    /// Force control: when servo is on, velocity along servoAxis is set each step to
    /// gain * (targetForce - measured), clipped to maxSpeed; measured = force on spheres . servoAxis.
    bool servo = false;
    Vec3 servoAxis = Vec3::UnitZ();
    double servoTargetForce = 0; ///< [N]
    double servoGain = 0;        ///< [m/(N s)]
    double servoMaxSpeed = 0;    ///< [m/s]
    Vec3 force = Vec3::Zero();   ///< total force the wall exerted on spheres in the last step [N]
    Vec3 displacementSinceBuild = Vec3::Zero();
    Vec3 lastMove = Vec3::Zero(); ///< translation in the last step
};

/// Energy bookkeeping [J]. balance = kinetic + strain terms + potential - (initial + input - losses).
struct EnergyLedger {
    double kinetic = 0;
    double gravityPotential = 0; ///< -sum m g.x, relative to the origin
    double contactStrain = 0;
    double bondStrain = 0;
    double frictionDissipated = 0; ///< Coulomb slip and shear energy released at separation
    double dampingDissipated = 0;  ///< local damping
    double dashpotDissipated = 0;  ///< viscous dashpots
    double bondBreakReleased = 0;  ///< strain energy of bonds at the instant they broke
    double boundaryWork = 0;       ///< work of moving walls and external loads on bodies
    double initialTotal = 0;       ///< stored + kinetic + potential when tracking started
    /// Energy present now.
    double mechanical() const { return kinetic + gravityPotential + contactStrain + bondStrain; }
    /// Closing error of the balance; near zero for a stable run.
    double residual() const {
        return mechanical() - (initialTotal + boundaryWork - frictionDissipated - dampingDissipated -
                               dashpotDissipated - bondBreakReleased);
    }
};

/// Settings of a run; all validated by Simulation::setSettings.
struct Settings {
    Vec3 gravity = Vec3(0, 0, -9.81);   ///< [m/s^2]
    double localDamping = 0.0;          ///< PFC local damping alpha, [0, 1)
    double neighbourSkin = 0.0;         ///< Verlet skin [m]; 0 picks 0.2 * mean radius
    StiffnessConvention stiffnessConvention = StiffnessConvention::PerBallSeries;
    bool trackEnergy = true;            ///< keep the energy ledger (friction, damping, dashpot losses)
    int threads = 1;
    /// Guards: a contact overlap above this fraction of the smaller radius stops the run.
    double maxOverlapRatio = 0.5;
    /// Guard: the run stops when |energy residual| exceeds this fraction of the energy scale.
    double maxEnergyResidualRatio = 0.5;
    /// Guard: bodies outside this box stop the run (default: unbounded).
    Vec3 domainMin = Vec3::Constant(-std::numeric_limits<double>::infinity());
    Vec3 domainMax = Vec3::Constant(std::numeric_limits<double>::infinity());
    /// Steps between the guard checks that need a full pass (energy balance).
    int guardInterval = 1000;
};

/// Statistics of the contact network at the end of the last step.
struct ContactStatistics {
    std::size_t sphereContacts = 0; ///< touching sphere-sphere pairs (bonded included)
    std::size_t wallContacts = 0;
    std::size_t intactBonds = 0;
    double meanForce = 0; ///< mean |force| over all touching contacts [N]
    double maxForce = 0;
};

class Simulation {
public:
    Simulation() = default;

    // ---- scene construction ------------------------------------------------------------------------
    /// Replace the settings; throws InputError for out-of-range values.
    void setSettings(const Settings& settings);
    const Settings& settings() const { return settings_; }

    /// Register a sphere material; returns its index.
    int addMaterial(const Material& material);
    /// Add a free sphere; its mass and inertia come from the material density. Returns the sphere index.
    int addSphere(const Vec3& position, double radius, int material, const Vec3& velocity = Vec3::Zero(),
                  int group = -1);
    /// Add a rigid clump of member spheres. Mass properties come from `solid` when given (a real solid,
    /// expressed in the same frame as the centres), otherwise from the union of the members (voxels).
    /// Returns the clump index; its member spheres are appended as consecutive sphere indices.
    int addClump(const std::vector<Vec3>& centres, const std::vector<double>& radii, int material,
                 const MassProperties* solid = nullptr, int group = -1);
    /// Bond two touching spheres (gap within 1e-6 of the smaller radius). Returns the bond index.
    int addBond(int sphereI, int sphereJ, const BondStrength& strength);
    int addPlane(const std::string& name, const Vec3& point, const Vec3& normal, const WallMaterial& material);
    int addMesh(const std::string& name, const std::vector<std::array<Vec3, 3>>& facets,
                const WallMaterial& material);

    // ---- control --------------------------------------------------------------------------------------
    /// Set the time step; throws InputError when it is above the critical step of the current contact
    /// network, unless allowAboveCritical is set (then the guards are the only protection).
    void setTimeStep(double dt, bool allowAboveCritical = false);
    double timeStep() const { return dt_; }
    /// Let the engine choose the step: safety * critical step, recomputed at every neighbour rebuild.
    /// This is rigorous for the linear contact law because every pair that can touch before the next
    /// rebuild is already a candidate. Without candidates, the step of one contact of the stiffest law
    /// on the lightest body is used.
    void setAutomaticTimeStep(double safety);
    /// Density scaling for quasi-static phases: every free body whose own bound on its highest frequency
    /// would keep the step below `factor` times the current critical step gets its mass and inertia
    /// multiplied until it no longer does; gravity still acts on the real mass, so equilibria (and the
    /// ratio criterion) are those of the real bed while the dynamics on the way are slower for the
    /// scaled bodies. Returns the largest scale applied. The energy ledger is not valid while scaled
    /// (switch trackEnergy off), and a scaled simulation cannot be saved: removeInertiaScaling first.
    double scaleInertiaForStep(double factor);
    void removeInertiaScaling();
    bool inertiaScaled() const { return !sphereScale_.empty(); }
    /// How often a fixed step was found above the critical one at a neighbour rebuild (the contact
    /// network stiffened); the guards then decide whether the run is really unstable.
    std::int64_t stepAboveCriticalCount() const { return aboveCritical_; }
    /// Critical step of the central-difference scheme for the current contacts and bonds, from a bound
    /// on the largest eigenfrequency (translation and rotation). Infinity when nothing touches.
    double criticalTimeStep();

    void setWallVelocity(int wall, const Vec3& velocity);
    void setWallServo(int wall, const Vec3& axis, double targetForce, double gain, double maxSpeed);
    void clearWallServo(int wall);
    void setSphereVelocity(int sphere, const Vec3& velocity, const Vec3& angularVelocity);
    void setSphereDofs(int sphere, unsigned fixedMask);
    void setClumpVelocity(int clump, const Vec3& velocity, const Vec3& angularVelocity);
    void setClumpDofs(int clump, unsigned fixedMask);
    /// Constant external force and torque (about the centroid) on a clump until changed.
    void setClumpExternalLoad(int clump, const Vec3& force, const Vec3& torque);
    /// A load that follows time and the clump's pose: called at the start of every step with the time
    /// and the clump's centroid and orientation at which that step's forces are evaluated, it sets the
    /// external force and torque (about the centroid) for the step. Only clumps given one pay for it. It
    /// is not part of the saved state (a function): set it again after loadState, which clears it.
    using ClumpLoad = std::function<void(double time, const Vec3& centroid, const Quat& orientation, Vec3& force,
                                         Vec3& torque)>;
    void setClumpLoad(int clump, ClumpLoad load);
    void clearClumpLoads() { clumpLoads_.clear(); }

    /// Advance n steps. Throws NumericalError from the guards with the step, bodies and likely cause.
    void step(std::int64_t n = 1);

    // ---- state access --------------------------------------------------------------------------------
    std::size_t sphereCount() const { return radius_.size(); }
    std::size_t clumpCount() const { return clumpMass_.size(); }
    double time() const { return time_; }
    std::int64_t stepCount() const { return steps_; }

    const std::vector<Vec3>& positions() const { return pos_; }
    const std::vector<Vec3>& velocities() const { return vel_; }
    const std::vector<Vec3>& angularVelocities() const { return omega_; }
    const std::vector<double>& radii() const { return radius_; }
    const std::vector<Vec3>& contactForces() const { return force_; } ///< per sphere, last step [N]
    const std::vector<Vec3>& contactTorques() const { return torque_; }
    double sphereMass(int s) const { return sphereMass_[s]; }
    int sphereClump(int s) const { return clumpOf_[s]; }
    int sphereGroup(int s) const { return group_[s]; }
    int sphereMaterial(int s) const { return material_[s]; }

    const Vec3& clumpPosition(int c) const { return clumpPos_[c]; }
    const Vec3& clumpVelocity(int c) const { return clumpVel_[c]; }
    const Quat& clumpOrientation(int c) const { return clumpQuat_[c]; }
    Vec3 clumpAngularVelocity(int c) const { return clumpOmega_[c]; }
    Vec3 clumpAngularMomentum(int c) const { return clumpAngMom_[c]; }
    double clumpMass(int c) const { return clumpMass_[c]; }
    const Vec3& clumpPrincipalInertia(int c) const { return clumpInertia_[c]; }
    const Vec3& clumpForce(int c) const { return clumpForce_[c]; } ///< contact force, last step

    const std::vector<Material>& materials() const { return materials_; }
    const std::vector<Bond>& bonds() const { return bonds_; }
    const std::vector<BondBreak>& bondBreaks() const { return breaks_; }
    std::size_t brokenInTension() const { return brokenTension_; }
    std::size_t brokenInShear() const { return brokenShear_; }
    const std::vector<Wall>& walls() const { return walls_; }

    /// Sum over the contacts of a sphere pair's stored shear force (force on the lower index) [N].
    /// Returns false when the pair is not a neighbour candidate.
    bool pairShearForce(int i, int j, Vec3& shear) const;
    /// Force on sphere i from sphere j in the last step (zero if not touching).
    Vec3 pairForce(int i, int j) const;

    /// Energy ledger at the current state (computes stored energies). Prescribed (kinematic) degrees of
    /// freedom are boundaries: their kinetic and potential energy is not counted, the work they do on
    /// the rest is boundary work.
    EnergyLedger energy() const;
    /// Start the balance afresh from the current state (after the scene or gravity was changed by hand).
    void rebaselineEnergy();
    /// Mean unbalanced force over free bodies / mean contact force.
    double unbalancedForceRatio() const;
    /// The same at the particle level, for beds of bonded clusters: the spheres of one group count as one
    /// body (their internal bond forces cancel), and the mean force is over contacts between different
    /// particles and with walls. This is the equilibrium measure of a bed; the per-sphere ratio of a
    /// bonded cluster is dominated by its bonds' small internal forces.
    double particleUnbalancedForceRatio() const;
    ContactStatistics contactStatistics() const;
    /// Number of neighbour-list rebuilds so far.
    std::int64_t neighbourBuilds() const { return builds_; }
    /// All candidate pairs (i < j) currently in the neighbour list.
    std::vector<std::pair<int, int>> candidatePairs() const;
    /// The skin in use [m].
    double skin() const { return skin_; }

    // ---- persistence ---------------------------------------------------------------------------------
    /// Everything needed to continue this run exactly (see State.h).
    State saveState() const;
    /// Replace this simulation by a saved one; stepping on gives bit-identical results to the run that
    /// saved it. Throws InputError when the tables are inconsistent (a corrupt or edited file).
    void loadState(const State& state);

private:
    struct PairHistory {
        Vec3 shear = Vec3::Zero();  ///< shear force on sphere i [N]
        std::int32_t bond = -1;     ///< intact bond index or -1
        std::int32_t touching = 0;  ///< the pair touched in the last step (its force is non-zero)
        double rootEffectiveMass = 0; ///< sqrt(m_i m_j / (m_i + m_j)) of the two bodies, for dashpots
    };
    struct WallContact {
        std::int32_t wall = -1, facet = -1;
        Vec3 shear = Vec3::Zero();
        Vec3 force = Vec3::Zero(); ///< force on the sphere, last step
    };
    struct EnergyAccumulator {
        double friction = 0, dashpot = 0, bondBreak = 0, damping = 0;
        double boundary = 0; ///< work put in through prescribed (kinematic) degrees of freedom
    };
    struct OverlapAlarm {
        int i = -1, j = -1; ///< j < 0: wall -(j+1)
        double ratio = 0;
    };

    void ensureReady();
    /// Per body, the sum over its contacts and bonds of the bound on each one's largest eigenvalue.
    void bodyEigenBounds(std::vector<double>& sphereSum, std::vector<double>& clumpSum) const;
    /// The largest of those bounds over the bodies that are not wholly prescribed.
    double largestFreeBound(const std::vector<double>& sphereSum, const std::vector<double>& clumpSum) const;
    void refreshTimeStep();
    double singleContactTimeStep() const;
    void rebuildLaws();
    void buildNeighbours();
    void buildWallCandidates();
    bool needsRebuild() const;
    template <bool kBonds, bool kDashpot, bool kEnergy>
    void computePairForces();
    void gatherAndIntegrate(bool keepPrevious);
    /// Split [0, n) into `threads` blocks of about equal work, from a per-item cost prefix sum.
    void balanceWork();
    /// The block of rows thread t of nt works on in the force (or gather) pass.
    std::pair<std::size_t, std::size_t> rowsOf(const std::vector<std::size_t>& split, int t, int nt) const;
    void integrateClumps(bool keepPrevious);
    void updateWalls();
    void checkGuardsAfterStep();
    void checkEnergyGuard();
    [[noreturn]] void failWithDiagnostic(const std::string& cause, const std::vector<int>& spheres) const;
    void placeClumpMembers(int c);
    /// Kinetic energy of the free (not prescribed) degrees of freedom of a sphere or clump, in the
    /// ledger's form (previous . current velocity).
    double freeKineticEnergyOfSphere(int s) const;
    double freeKineticEnergyOfClump(int c) const;

    Settings settings_;
    double dt_ = 0;
    double autoSafety_ = 0; ///< > 0: automatic time step
    std::int64_t aboveCritical_ = 0;
    double time_ = 0;
    std::int64_t steps_ = 0;
    std::int64_t builds_ = 0;
    double skin_ = 0;
    bool ready_ = false;
    bool lawsDirty_ = true;
    bool anyDashpot_ = false;
    bool needsRebuild_ = false;
    bool bodiesInvalid_ = false;

    std::vector<Material> materials_;
    std::vector<ContactLaw> pairLaw_;  ///< materials x materials
    std::vector<ContactLaw> wallLaw_;  ///< walls x materials

    // spheres (structure of arrays)
    std::vector<Vec3> pos_, vel_, omega_, force_, torque_;
    std::vector<double> radius_, sphereMass_, invMass_, invInertia_;
    std::vector<std::int32_t> material_, clumpOf_, group_;
    std::vector<std::uint8_t> dofs_;
    std::vector<Vec3> posAtBuild_;

    // clumps
    std::vector<Vec3> clumpPos_, clumpVel_, clumpOmega_, clumpAngMom_, clumpInertia_, clumpForce_, clumpTorque_;
    std::vector<Vec3> clumpExtForce_, clumpExtTorque_;
    std::vector<Quat> clumpQuat_;
    std::vector<std::pair<std::int32_t, ClumpLoad>> clumpLoads_;
    std::vector<double> clumpMass_;
    std::vector<std::uint8_t> clumpDofs_;
    std::vector<std::int32_t> clumpBegin_, clumpEnd_; ///< members of clump c: [begin[c], end[c])
    std::vector<Vec3> memberOffset_;             ///< per sphere, body frame (zero for free spheres)
    std::vector<std::int32_t> freeSpheres_;      ///< spheres not in a clump

    // bonds
    std::vector<Bond> bonds_;
    std::vector<BondBreak> breaks_;
    std::size_t brokenTension_ = 0, brokenShear_ = 0;
    std::vector<std::vector<std::int32_t>> bondPartners_; ///< per sphere: bonded partners j > i

    // neighbour pairs, CSR by i, columns sorted
    std::vector<std::int32_t> pairStart_, pairJ_;
    std::vector<PairHistory> pairHist_;
    std::vector<Vec3> pairForce_;  ///< force on i, last step
    std::vector<Vec3> pairTorqueJ_; ///< torque on j about its centre, last step
    std::vector<std::int32_t> revStart_, revPair_; ///< per sphere j: pairs (i, j) with i < j

    std::vector<std::size_t> forceSplit_, gatherSplit_; ///< work-balanced row blocks per thread

    // wall contacts, CSR by sphere
    std::vector<std::int32_t> wallStart_;
    std::vector<WallContact> wallContacts_;

    std::vector<Wall> walls_;

    // energy
    // The ledger is evaluated at the last force evaluation (step n): positions x_n and, for kinetic
    // energy, v_{n-1/2} . v_{n+1/2}, which the central-difference scheme conserves exactly for a linear
    // spring. So the balance closes to round-off in a stable linear run and opens up when it is not.
    // They are kept only on the steps after which the ledger can be read (the last step of a step()
    // call and the guard checks), so the ledger costs almost nothing in between.
    std::vector<Vec3> velPrev_, omegaPrev_;
    std::int64_t previousKeptAt_ = -1; ///< step count after which velPrev_ is valid
    std::vector<Vec3> clumpPosPrev_, clumpVelPrev_;
    std::vector<Quat> clumpQuatPrev_;
    std::vector<EnergyAccumulator> energyAcc_; ///< per sphere (deterministic sums)
    std::vector<double> clumpDampingAcc_, clumpWorkAcc_;
    double boundaryWork_ = 0;
    double initialEnergy_ = 0;
    bool energyStarted_ = false;
    double energyScale_ = 0;

    // guards
    std::vector<OverlapAlarm> alarms_; ///< per thread

    // density scaling (empty when off); sphere inverse masses hold the scaled values meanwhile
    std::vector<double> sphereScale_, clumpScale_;
    double clumpScale(std::size_t c) const { return clumpScale_.empty() ? 1.0 : clumpScale_[c]; }
};

} // namespace bdem::core
