#pragma once
// The DEM engine: spheres, bonded clusters, rigid clumps, walls; linear contact with Coulomb friction,
// contact bonds, local damping, central-difference integration, linked-cell Verlet neighbour lists.
//
// Determinism: every force is computed once per contact and summed per body in a fixed order (pairs
// sorted by (i, j), i < j; each body sums its own row in pair order, then its column in decreasing i,
// then its mirror pairs), so the state after any number of steps is bit-identical for any thread count
// or process count. The rows are passed in decreasing order, so a row adds its pairs' reactions straight
// into its partners' sums (whose rows have been passed already), which stay in cache; only the pairs
// that reach into a later thread block are added after the pass (the block's halo). No atomics are used
// in the step.

#include "bdem/core/Material.h"
#include "bdem/core/MassProperties.h"
#include "bdem/core/State.h"
#include "bdem/core/Types.h"

#include <array>
#include <cstddef>
#include <cstdint>
#include <functional>
#include <limits>
#include <string>
#include <utility>
#include <vector>

namespace bdem::core {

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

/// Statistics of the contact network at the end of the last step.
struct ContactStatistics {
    std::size_t sphereContacts = 0; ///< touching sphere-sphere pairs (bonded included)
    std::size_t wallContacts = 0;
    std::size_t mirrorContacts = 0; ///< touching pairs of a sphere and a mirror image (its own included)
    std::size_t intactBonds = 0;
    /// mean |force| over all touching contacts, a sphere's with its own mirror image counting half [N]
    double meanForce = 0;
    double maxForce = 0;
};

/// The largest eigenfrequency of the current contacts by power iteration (Simulation::spectralTimeStep).
struct SpectralStep {
    double criticalStep = std::numeric_limits<double>::infinity(); ///< 2 / sqrt(largestEigenvalue) [s]
    double largestEigenvalue = 0;  ///< of M^-1 K over the touching contacts and intact bonds [1/s^2]
    int iterations = 0;
    double relativeChange = 1.0;   ///< of the estimate in the last iteration
    std::size_t contacts = 0;      ///< springs in K (touching pairs, intact bonds, touching walls)
};

/// What this process spent on messages in steps shared by several processes (Simulation::step under
/// -parallel), since the last reset: counted on each process for its own messages.
struct ParallelTraffic {
    double replicaSeconds = 0; ///< sending the state at a step() call and getting it back at its end
    double stepSeconds = 0;    ///< the exchanges of each step: ghosts, cross pairs, loads, shared clumps, flags
    double shareSeconds = 0;   ///< the whole state round, at rebuilds and energy checks
    double replicaBytes = 0, stepBytes = 0, shareBytes = 0; ///< sent and received by this process
    std::int64_t steps = 0, calls = 0, shares = 0;
};
ParallelTraffic& parallelTraffic();

class Simulation {
public:
    Simulation() = default;

    // ---- scene construction ------------------------------------------------------------------------
    /// Replace the settings; throws InputError for out-of-range values.
    void setSettings(const Settings& settings);
    const Settings& settings() const { return st_.settings; }
    /// The pair law on four pairs at a time (default) or on one, and with AVX2 where the processor has
    /// it (default) or on the baseline's vectors: the same bits every way (tests/physics/VectorKernelTest.cpp);
    /// the switches are for that test and for benchmarks.
    void setVectorKernel(bool on, bool allowAvx2 = true) {
        vectorKernel_ = on;
        avx2Kernel_ = allowAvx2;
    }
    /// Skip the spheres held at rest among held spheres at rest (default) or step them as any other:
    /// the same bits for every moving body either way (tests/physics/HeldAtRestTest.cpp); the switch
    /// is for that test and for benchmarks.
    void setHeldAtRestSkipped(bool on) {
        heldAtRestSkipped_ = on;
        forgetFrozenSpheres();
    }
    /// Spheres the steps skip since the last neighbour rebuild: held at rest (all degrees of freedom
    /// fixed, zero velocity and spin, in no clump) with every pair partner held at rest too, and no wall
    /// or mirror image near them. Nothing about them or their pairs can change while that holds.
    std::size_t frozenSphereCount() const;
    /// Rows the last neighbour rebuild copied rather than searched: frozen spheres with only held spheres
    /// at rest in the cells around them (for tests and benchmarks).
    std::size_t rowsKeptAtLastRebuild() const { return rowsKeptAtLastRebuild_; }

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
    double timeStep() const { return st_.timeStep; }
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
    std::int64_t stepAboveCriticalCount() const { return st_.stepsAboveCritical; }
    /// Critical step of the central-difference scheme for the current contacts and bonds, from a bound
    /// on the largest eigenfrequency (translation and rotation). Infinity when nothing touches.
    double criticalTimeStep();
    /// The step at which the central difference scheme goes unstable for the contacts that touch now
    /// and the intact bonds: 2 / sqrt(largest eigenvalue of M^-1 K), by power iteration (a Rayleigh
    /// quotient, which rises to the largest eigenvalue from below), warm-started from the last call's
    /// vector. Unlike criticalTimeStep it is not a bound: contacts that close later are not in it, and
    /// the iteration stops at `tolerance` (relative change per iteration). Serial and in a fixed order,
    /// so the same for any thread count. Dashpots are not in it (they lower the limit slightly).
    SpectralStep spectralTimeStep(int maxIterations = 60, double tolerance = 1e-4);
    /// The limit the automatic step is a fraction of, and that a fixed step is checked against:
    /// criticalTimeStep() or the spectral one with its margins, as Settings::stepLimit says.
    double limitingTimeStep();

    void setWallVelocity(int wall, const Vec3& velocity);
    void setWallServo(int wall, const Vec3& axis, double targetForce, double gain, double maxSpeed);
    void clearWallServo(int wall);
    void setSphereVelocity(int sphere, const Vec3& velocity, const Vec3& angularVelocity);
    void setSphereDofs(int sphere, unsigned fixedMask);
    void setClumpVelocity(int clump, const Vec3& velocity, const Vec3& angularVelocity);
    /// DofMask bits; the held rotation axes (two or none; InputError for one) take the clump's spin about
    /// them away at once, the kinetic energy it had there counted as boundary work.
    void setClumpDofs(int clump, unsigned fixedMask);
    /// Declare clump c the kept part of a body that the mirror planes `planes` (Settings::mirrorPlanes
    /// bits) cut: it meets no image of itself through them, and moves only as the symmetric body can
    /// (no translation along a cut plane's normal; rotation only about that normal when one plane cuts
    /// it, none when two or more do). Its mass and inertia are its own (the part's).
    void setClumpMirrorCut(int clump, unsigned planes);
    unsigned clumpMirrorCut(int clump) const { return st_.clumpMirrorCut[static_cast<std::size_t>(clump)]; }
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
    /// The other processes of a run under -parallel: step each state that process 0's step() calls send,
    /// until process 0 calls endParallelRun. Returns at once without a parallel communicator.
    static void serveParallelSteps();
    /// Process 0: release the processes waiting in serveParallelSteps (no-op elsewhere).
    static void endParallelRun();

    // ---- state access --------------------------------------------------------------------------------
    std::size_t sphereCount() const { return st_.radius.size(); }
    std::size_t clumpCount() const { return st_.clumpMass.size(); }
    /// Candidate pairs of a sphere with a mirror image (including its own) in the neighbour list.
    std::size_t mirrorPairCount() const { return st_.mirrorI.size(); }
    double time() const { return st_.time; }
    std::int64_t stepCount() const { return st_.steps; }

    const std::vector<Vec3>& positions() const { return st_.position; }
    const std::vector<Vec3>& velocities() const { return st_.velocity; }
    const std::vector<Vec3>& angularVelocities() const { return st_.spin; }
    const std::vector<double>& radii() const { return st_.radius; }
    const std::vector<Vec3>& contactForces() const { return st_.force; } ///< per sphere, last step [N]
    const std::vector<Vec3>& contactTorques() const { return st_.torque; }
    double sphereMass(int s) const { return st_.mass[s]; }
    int sphereClump(int s) const { return st_.clump[s]; }
    int sphereGroup(int s) const { return st_.group[s]; }
    int sphereMaterial(int s) const { return st_.material[s]; }

    const Vec3& clumpPosition(int c) const { return st_.clumpPosition[c]; }
    const Vec3& clumpVelocity(int c) const { return st_.clumpVelocity[c]; }
    const Quat& clumpOrientation(int c) const { return st_.clumpOrientation[c]; }
    Vec3 clumpAngularVelocity(int c) const { return st_.clumpSpin[c]; }
    Vec3 clumpAngularMomentum(int c) const { return st_.clumpAngularMomentum[c]; }
    double clumpMass(int c) const { return st_.clumpMass[c]; }
    const Vec3& clumpPrincipalInertia(int c) const { return st_.clumpInertia[c]; }
    const Vec3& clumpForce(int c) const { return st_.clumpForce[c]; } ///< contact force, last step

    const std::vector<Material>& materials() const { return st_.materials; }
    const std::vector<Bond>& bonds() const { return st_.bonds; }
    const std::vector<BondBreak>& bondBreaks() const { return st_.breaks; }
    std::size_t brokenInTension() const { return brokenTension_; }
    std::size_t brokenInShear() const { return brokenShear_; }
    const std::vector<Wall>& walls() const { return st_.walls; }

    /// Sum over the contacts of a sphere pair's stored shear force (force on the lower index) [N].
    /// Returns false when the pair is not a neighbour candidate.
    bool pairShearForce(int i, int j, Vec3& shear) const;
    /// Force on sphere i from sphere j in the last step (zero if not touching).
    Vec3 pairForce(int i, int j) const;
    /// A touching pair of sphere i and the mirror image of sphere j (i <= j; i == j: its own image).
    struct ImageContact {
        int i = -1, j = -1;
        MirrorImage image;        ///< where j's image is: image.point(position of j)
        Vec3 force = Vec3::Zero(); ///< on i from the image, last step [N]; j takes -image.vector(force)
    };
    /// The touching pairs with a mirror image (none without mirror planes).
    std::vector<ImageContact> imageContacts() const;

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
    /// Mass centre of the bodies that move (free spheres and clumps; held ones left out), unwrapped: how
    /// far it sinks over a time is the bed's creep, its loss of potential energy over M g. `exceptClump`:
    /// that clump left out too (-1: none).
    Vec3 freeMassCentre(int exceptClump = -1) const;
    /// Number of neighbour-list rebuilds so far.
    std::int64_t neighbourBuilds() const { return st_.neighbourBuilds; }
    /// All candidate pairs (i < j) currently in the neighbour list.
    std::vector<std::pair<int, int>> candidatePairs() const;
    /// How many there are, without the list (a benchmark's report must not set its peak memory).
    std::size_t candidatePairCount() const { return st_.pairJ.size(); }
    /// The skin in use [m].
    double skin() const { return st_.skin; }

    // ---- periodic axis (Settings::periodicAxis) ----------------------------------------------------------
    // Positions stay unwrapped: a body that crosses the boundary keeps moving continuously, so
    // displacements and settlements are plain differences and a run is bit-identical to its unwrapped
    // twin as long as no pair interacts across the boundary. These give the wrapped view.
    /// Which period x lies in: floor((x - origin) / length) along the axis; 0 without a periodic axis.
    std::int64_t periodicImage(const Vec3& x) const;
    /// x moved by whole periods into [origin, origin + length) along the axis; x itself without one.
    Vec3 wrappedPosition(const Vec3& x) const;
    /// A separation d moved by whole periods to its nearest image; d itself without a periodic axis.
    Vec3 nearestImage(Vec3 d) const;

    // ---- persistence ---------------------------------------------------------------------------------
    /// Everything needed to continue this run exactly (see State.h).
    State saveState() const;
    /// Replace this simulation by a saved one; stepping on gives bit-identical results to the run that
    /// saved it. Throws InputError when the tables are inconsistent (a corrupt or edited file).
    void loadState(const State& state);

private:
    struct OverlapAlarm {
        int i = -1, j = -1; ///< j < 0: wall -(j+1)
        double ratio = 0;
    };

    void ensureReady();
    void checkMirrorScene() const;
    /// The world axes (bits 0..2) clump c turns about when its rotation is not prescribed: all three, one
    /// (a planar rotation) or none, as its held axes and the mirror planes that cut it leave them.
    unsigned clumpFreeRotationAxes(std::size_t c) const;
    /// Sets clump c's spin (and the angular momentum it means), moves its members along and books the
    /// change of its kinetic energy from kineticEnergyBefore as boundary work.
    void replaceClumpSpin(int c, const Vec3& angularVelocity, double kineticEnergyBefore);
    /// Contact, weight and external load on clump c, less what a mirror plane that cuts it holds.
    Vec3 clumpUnbalancedForce(std::size_t c) const;
    /// Per body, the sum over its contacts and bonds of the bound on each one's largest eigenvalue.
    /// Which contacts bodyEigenBounds takes, and how: every candidate summed (the bound), or of the
    /// candidates that neither touch nor are bonded only the largest per body (the spectral step's margin).
    enum class BoundPart { AllSummed, LargestOpen };
    void bodyEigenBounds(std::vector<double>& sphereSum, std::vector<double>& clumpSum,
                         BoundPart part = BoundPart::AllSummed) const;
    /// The largest of those bounds over the bodies that are not wholly prescribed.
    double largestFreeBound(const std::vector<double>& sphereSum, const std::vector<double>& clumpSum) const;
    void refreshTimeStep();
    double singleContactTimeStep() const;
    void rebuildLaws();
    void buildNeighbours();
    void buildWallCandidates();
    /// A mesh wall's contact rows of one sphere name each facet within reach, so a sphere over an edge
    /// shared by two facets would be pushed twice. Returns -1 when wall row k of sphere s (at x, seen
    /// from the walls) is a contact of its own, or the row that makes it: a facet whose face the sphere
    /// touches, or the nearest of the edge and vertex contacts, of the same mesh.
    int meshRowShadow(std::size_t s, int k, const Vec3& x) const;
    /// The periodic shifts of the pairs and spheres from the positions at the last rebuild.
    void computePeriodicShifts(const std::vector<Vec3>& atBuild);
    /// Where sphere s at x stands for its wall contacts: moved along a periodic axis by the whole
    /// periods it was outside the base period at the last rebuild (walls are built in that period).
    Vec3 wallSidePosition(std::size_t s, Vec3 x) const {
        if (!sphereShift_.empty()) x[st_.settings.periodicAxis] -= sphereShift_[s];
        return x;
    }
    /// Centre-to-centre vector from i to its pair p's sphere j at xj, through the pair's image.
    Vec3 pairSeparation(int p, const Vec3& xi, const Vec3& xj) const {
        Vec3 d = xj - xi;
        if (!pairShift_.empty()) d[st_.settings.periodicAxis] -= pairShift_[p];
        return d;
    }
    bool needsRebuild() const;
    /// The mirror pairs for the grid of buildNeighbours, merged with the old ones to carry history.
    template <class CellsNear>
    void buildMirrorPairs(CellsNear&& cellsNear, double rMax);
    /// Forces of the mirror pairs, added to the spheres' force and torque before the gather (serial,
    /// in pair order: the pairs lie in a thin layer by the planes).
    template <bool kDashpot, bool kEnergy>
    void computeMirrorForces();
    template <bool kBonds, bool kDashpot, bool kEnergy>
    void computePairForces();
    /// haloStart_ and haloPair_ for the blocks of forceSplit_, which cover this process's rows [first, end).
    void collectHalos(std::size_t first, std::size_t end);
    /// The reactions of block b's halo pairs on its spheres, after every row has been passed.
    void addHaloReactions(std::size_t block);
    /// Pair p's force and torque on j, added to j's sum; a sphere whose row wrote nothing (most of a
    /// loose bed) starts from zero, so that a free sphere costs no force stream.
    void addReactionTo(std::size_t j, int p);
    void gatherAndIntegrate(bool keepPrevious);
    /// Split [0, n) into `threads` blocks of about equal work, from a per-item cost prefix sum.
    void balanceWork();
    /// The block of rows thread t of nt works on in the force (or gather) pass.
    std::pair<std::size_t, std::size_t> rowsOf(const std::vector<std::size_t>& split, int t, int nt) const;
    void integrateClumps(bool keepPrevious);
    void updateWalls();
    void checkGuardsAfterStep();
    /// The guard box of the settings, open along a periodic axis.
    std::pair<Vec3, Vec3> guardBox() const;
    void checkEnergyGuard();
    [[noreturn]] void failWithDiagnostic(const std::string& cause, const std::vector<int>& spheres) const;
    void placeClumpMembers(int c);
    /// Kinetic energy of the free (not prescribed) degrees of freedom of a sphere or clump, in the
    /// ledger's form (previous . current velocity).
    double freeKineticEnergyOfSphere(int s) const;
    double freeKineticEnergyOfClump(int c) const;

    // ---- a run shared by several processes (Distributed.cpp) ---------------------------------------------
    struct Distribution;
    Distribution* dist_ = nullptr; ///< set only during a step() call shared by several processes
    bool leadsParallelRun() const;
    void leadParallelSteps(std::int64_t count);
    std::vector<std::byte> packReplica(std::int64_t count);
    /// Everything the other processes need to step this state, written to `out` (bytes or a digest).
    template <class Out>
    void writeReplica(Out& out);
    std::pair<std::uint64_t, std::uint64_t> replicaDigest();
    std::int64_t adoptReplica(const std::vector<std::byte>& bytes, std::vector<std::int32_t>& loadedClumps);
    void startDistribution(Distribution& distribution, const std::vector<std::int32_t>& loadedClumps);
    /// Cut the spheres into the processes' blocks and list what each step exchanges (at every rebuild).
    void distributeWork();
    void exchangeGhosts();
    void exchangeCrossPairs();
    void shareSharedClumps();
    void shareWallContactForces();
    void reduceStepFlags();
    /// Every process's blocks to every process (or to process 0 only), with the bonds broken meanwhile.
    void shareState(bool rootOnly);
    /// Per sphere j, the pairs (i, j) in increasing i, from the candidate table.
    void buildReverseIndex();
    /// The bond partners, break counts and free spheres of the state's tables.
    void deriveBondsAndFreeSpheres();
    /// The steps of step(), on this process's block when shared.
    void advance(std::int64_t count);

    // Everything that a saved state must hold (State.h declares it); the rest below is derived.
    State st_;
    bool ready_ = false;
    bool vectorKernel_ = true, avx2Kernel_ = true;
    bool heldAtRestSkipped_ = true;
    bool lawsDirty_ = true;
    bool anyDashpot_ = false;
    bool bodiesInvalid_ = false;

    std::vector<ContactLaw> pairLaw_;  ///< materials x materials
    std::vector<ContactLaw> wallLaw_;  ///< walls x materials

    std::vector<std::int32_t> freeSpheres_;      ///< spheres not in a clump
    std::vector<std::pair<std::int32_t, ClumpLoad>> clumpLoads_;
    std::size_t brokenTension_ = 0, brokenShear_ = 0;
    std::vector<std::vector<std::int32_t>> bondPartners_; ///< per sphere: bonded partners j > i
    std::vector<std::int32_t> revStart_; ///< per sphere j: where its pairs (i, j), i < j, would start in a column index
    std::vector<std::size_t> forceSplit_, gatherSplit_; ///< work-balanced row blocks per thread
    /// Per block of forceSplit_: the pairs (i, j) with j in the block and i before it, in increasing
    /// pair order. Their reactions are added to j after the pass (in decreasing order, as a serial pass
    /// adds them), since the row that computes them belongs to another thread or process.
    std::vector<std::int32_t> haloStart_, haloPair_;
    /// Per sphere, this step: 1 when the pair pass wrote its force and torque (its row, or a partner's
    /// reaction). A row with no lane and no wall to add (most spheres of a loose bed) writes neither, and
    /// a reaction, a mirror pair or the gather takes zero for it, which is what the row would have
    /// written: two memory streams fewer for a free sphere.
    std::vector<std::uint8_t> rowWritten_;
    /// Per sphere, non-zero where frozenSphereCount() counts it (empty when none is): the pair pass
    /// leaves its row and the gather its sum as they were, which is what they would compute again.
    /// Classified at every neighbour rebuild. 1: skipped from the second pass after it, since a rebuild
    /// zeroes the pair forces that the first pass writes again; 2: its row and forces were carried over
    /// the rebuild as they stood, so skipped from the first.
    std::vector<std::uint8_t> frozen_;
    std::size_t rowsKeptAtLastRebuild_ = 0;
    /// Per sphere, 1 for a held sphere at rest (all degrees of freedom fixed, zero velocity and spin, in
    /// no clump); empty when there is none. Found at the start of every step() call: only a tool's
    /// calls between them can change it.
    std::vector<std::uint8_t> still_;
    void findStillSpheres();
    static bool heldAtRest(const State& st, std::size_t s) {
        return st.clump[s] < 0 && st.dofs[s] == FixAll && st.velocity[s].isZero(0.0) && st.spin[s].isZero(0.0);
    }
    bool frozenPairsEvaluated_ = false; ///< a pair pass has run since frozen_ was classified
    /// The lowest frozen_ value this step's pair pass skipped (0: none): so does its gather.
    std::uint8_t frozenSkipFromThisStep_ = 0;
    void classifyFrozenSpheres();
    /// After a sphere, clump or wall is added: the scene must be made ready again, and a ledger already
    /// started closes its balance afresh then.
    void bodiesAdded();
    void forgetFrozenSpheres() {
        frozen_.clear();
        frozenPairsEvaluated_ = false;
    }
    /// Periodic axis only (empty otherwise): per pair, the whole periods between j's image and i's
    /// (subtracted from xj - xi); per sphere, the periods its position was outside the base one at the
    /// last rebuild [m]. Both are fixed between rebuilds and derived again on loading.
    std::vector<double> pairShift_, sphereShift_;

    // The energy ledger is evaluated at the last force evaluation (step n): positions x_n and, for kinetic
    // energy, v_{n-1/2} . v_{n+1/2}, which the central-difference scheme conserves exactly for a linear
    // spring. So the balance closes to round-off in a stable linear run and opens up when it is not.
    // The previous velocities (st_.previousVelocity ...) are kept only on the steps after which the
    // ledger can be read (the last step of a step() call and the guard checks), so the ledger costs
    // almost nothing in between.

    // guards
    std::vector<OverlapAlarm> alarms_; ///< per thread

    // density scaling (empty when off); sphere inverse masses hold the scaled values meanwhile
    std::vector<double> sphereScale_, clumpScale_;
    double clumpScale(std::size_t c) const { return clumpScale_.empty() ? 1.0 : clumpScale_[c]; }
};

} // namespace bdem::core
