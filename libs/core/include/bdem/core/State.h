#pragma once
// The complete state of a Simulation as declared tables: what a stage file must hold so that a run read
// back from it continues bit-identically. The Simulation keeps its persistent data in one State, so
// saving and loading copy tables, and everything that handles a state (saving, loading, validation,
// removing spheres, the VTK state files) walks the one declaration in forEachColumn below. Adding a
// column is one line there (and the member it names); no reader or writer changes.
//
// Derived data (contact laws, reverse indices, thread splits, bonded partners) is not part of it;
// Simulation::loadState rebuilds it.

#include "bdem/core/Records.h"

#include <cstdint>
#include <string>
#include <type_traits>
#include <utility>
#include <vector>

namespace bdem::core {

/// The tables of a state. A table's rows are its first declared column (or its record vector).
enum class Table : std::uint8_t {
    Run,          ///< one row: time, step, settings, ledger totals
    Materials,    ///< sphere materials
    Spheres,      ///< one row per sphere
    Clumps,       ///< one row per rigid clump
    Bonds,        ///< contact bonds, intact and broken
    Breaks,       ///< bond failures
    PairRows,     ///< CSR row starts of the candidate pairs: spheres + 1 rows when prepared, else none
    Pairs,        ///< candidate pairs (i < j) with their history
    WallRows,     ///< CSR row starts of the wall contacts: spheres + 1 rows when prepared, else none
    WallContacts, ///< sphere-wall candidates with their history
    Walls,        ///< planes and meshes (facets are nested in the wall record)
    MirrorPairs   ///< pairs of a sphere and the image of one through mirror planes, with their history
};
const char* tableName(Table table);

/// When a column must be filled.
enum class Presence : std::uint8_t {
    Always,  ///< one entry per row of its table
    Optional ///< empty, or one entry per row (ledger columns: kept only while the energy ledger runs)
};

/// What a loaded value must satisfy, beyond its table's length.
enum class Check : std::uint8_t {
    Any,          ///< nothing (integers whose meaning is free)
    Finite,       ///< a finite number (every component)
    Positive,     ///< finite and > 0
    NonNegative,  ///< finite and >= 0
    IndexOf,      ///< a row of table `ref`
    IndexOrNone,  ///< a row of table `ref`, or -1
    AtMost,       ///< an integer in [0, limit]
    RowStarts     ///< non-decreasing from 0, ending at the row count of table `ref` (CSR)
};

struct ColumnInfo {
    const char* name;   ///< as written to the state file
    Table table;
    const char* unit;   ///< SI unit, "-" for none
    Check check = Check::Finite;
    Presence presence = Presence::Always;
    Table ref = Table::Run;    ///< for IndexOf, IndexOrNone and RowStarts
    std::int64_t limit = 0;    ///< for AtMost
};

/// A column of a table stored as its own vector (structure of arrays).
template <class T>
struct Column {
    ColumnInfo info;
    std::vector<T>& values;
};
/// A field of a table stored as a vector of records (bonds, breaks, walls, materials).
template <class Row, class T>
struct Field {
    ColumnInfo info;
    std::vector<Row>& rows;
    T& (*at)(Row&);
};
/// One value of the Run table.
template <class T>
struct Value {
    ColumnInfo info;
    T& value;
};

struct State {
    // ---- run (scalars) -------------------------------------------------------------------------------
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
    /// The mirror planes that cut the clump (Settings::mirrorPlanes bits): the clump is the kept part of
    /// a body that the plane halves, and moves only as the symmetric body can.
    std::vector<std::uint8_t> clumpMirrorCut;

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

    // ---- mirror pairs (i <= j; image: the mirror planes j is seen through), sorted by (i, j, image) ------
    std::vector<std::int32_t> mirrorI, mirrorJ, mirrorTouching;
    std::vector<std::uint8_t> mirrorImage;
    std::vector<Vec3> mirrorShear, mirrorForce;

    // ---- the spectral step limit's warm start -------------------------------------------------------------
    /// The last power iteration's vector, per body (every sphere, then every clump; a clump member's entry
    /// is unused): the next estimate starts from it, so a run continued from a saved state takes the
    /// same steps. Optional: empty before the first estimate, and dropped with the neighbour tables.
    std::vector<Vec3> stepModeTranslation, stepModeRotation, clumpStepModeTranslation, clumpStepModeRotation;

    // ---- energy ledger --------------------------------------------------------------------------------
    bool energyStarted = false;
    /// Close the ledger's balance afresh on loading (set when bodies were removed).
    bool rebaselineEnergy = false;
    double initialEnergy = 0, boundaryWork = 0, energyScale = 0;
    std::int64_t previousKeptAt = -1;
    std::vector<Vec3> previousVelocity, previousSpin, clumpPreviousPosition, clumpPreviousVelocity;
    std::vector<Quat> clumpPreviousOrientation;
    /// per sphere: friction, dashpot, bond break, damping, boundary work [J]
    std::vector<double> accFriction, accDashpot, accBondBreak, accDamping, accBoundary;
    std::vector<double> clumpDampingAcc, clumpWorkAcc;
};

/// The declaration: every column of every table, in file order. `visit` is called with a Column<T>,
/// Field<Row, T> or Value<T> for each.
template <class Visit>
void forEachColumn(State& s, Visit&& visit) {
    using T = Table;
    using C = Check;
    constexpr Presence optional = Presence::Optional;
    // run
    visit(Value<double>{{"time", T::Run, "s"}, s.time});
    visit(Value<std::int64_t>{{"steps", T::Run, "-", C::Any}, s.steps});
    visit(Value<double>{{"timeStep", T::Run, "s", C::NonNegative}, s.timeStep});
    visit(Value<double>{{"timeStepSafety", T::Run, "-", C::NonNegative}, s.timeStepSafety});
    visit(Value<std::int64_t>{{"stepsAboveCritical", T::Run, "-", C::Any}, s.stepsAboveCritical});
    visit(Value<std::int64_t>{{"neighbourBuilds", T::Run, "-", C::Any}, s.neighbourBuilds});
    visit(Value<double>{{"skin", T::Run, "m", C::NonNegative}, s.skin});
    visit(Value<bool>{{"rebuildPending", T::Run, "-", C::Any}, s.rebuildPending});
    visit(Value<bool>{{"prepared", T::Run, "-", C::Any}, s.prepared});
    visit(Value<bool>{{"energyStarted", T::Run, "-", C::Any}, s.energyStarted});
    visit(Value<bool>{{"rebaselineEnergy", T::Run, "-", C::Any}, s.rebaselineEnergy});
    visit(Value<double>{{"initialEnergy", T::Run, "J"}, s.initialEnergy});
    visit(Value<double>{{"boundaryWork", T::Run, "J"}, s.boundaryWork});
    visit(Value<double>{{"energyScale", T::Run, "J", C::NonNegative}, s.energyScale});
    visit(Value<std::int64_t>{{"previousKeptAt", T::Run, "-", C::Any}, s.previousKeptAt});
    Settings& g = s.settings;
    visit(Value<Vec3>{{"settingGravity", T::Run, "m/s^2"}, g.gravity});
    visit(Value<double>{{"settingLocalDamping", T::Run, "-", C::NonNegative}, g.localDamping});
    visit(Value<double>{{"settingNeighbourSkin", T::Run, "m", C::NonNegative}, g.neighbourSkin});
    visit(Value<StiffnessConvention>{{"settingStiffnessConvention", T::Run, "-", C::AtMost, {}, {}, 1},
                                     g.stiffnessConvention});
    visit(Value<bool>{{"settingTrackEnergy", T::Run, "-", C::Any}, g.trackEnergy});
    visit(Value<double>{{"settingMaxOverlapRatio", T::Run, "-", C::Positive}, g.maxOverlapRatio});
    visit(Value<double>{{"settingMaxEnergyResidualRatio", T::Run, "-", C::Positive}, g.maxEnergyResidualRatio});
    // the guard box may be unbounded (infinite), so only NaN is refused there: Any plus the engine's checks
    visit(Value<Vec3>{{"settingDomainMin", T::Run, "m", C::Any}, g.domainMin});
    visit(Value<Vec3>{{"settingDomainMax", T::Run, "m", C::Any}, g.domainMax});
    visit(Value<int>{{"settingGuardInterval", T::Run, "-", C::AtMost, {}, {}, 1000000000}, g.guardInterval});
    // -1 (none) is checked by the engine's settings
    visit(Value<int>{{"settingPeriodicAxis", T::Run, "-", C::Any}, g.periodicAxis});
    visit(Value<double>{{"settingPeriodicOrigin", T::Run, "m"}, g.periodicOrigin});
    visit(Value<double>{{"settingPeriodicLength", T::Run, "m", C::NonNegative}, g.periodicLength});
    visit(Value<StepLimit>{{"settingStepLimit", T::Run, "-", C::AtMost, {}, {}, 1}, g.stepLimit});
    visit(Value<int>{{"settingMirrorPlanes", T::Run, "-", C::AtMost, {}, {}, 63}, g.mirrorPlanes});
    visit(Value<Vec3>{{"settingMirrorLower", T::Run, "m"}, g.mirrorLower});
    visit(Value<Vec3>{{"settingMirrorUpper", T::Run, "m"}, g.mirrorUpper});

    // materials
    using M = Material;
    visit(Field<M, std::string>{{"materialName", T::Materials, "-", C::Any}, s.materials,
                                [](M& m) -> std::string& { return m.name; }});
    visit(Field<M, double>{{"materialNormalStiffness", T::Materials, "N/m", C::Positive}, s.materials,
                           [](M& m) -> double& { return m.normalStiffness; }});
    visit(Field<M, double>{{"materialShearStiffness", T::Materials, "N/m", C::NonNegative}, s.materials,
                           [](M& m) -> double& { return m.shearStiffness; }});
    visit(Field<M, double>{{"materialFriction", T::Materials, "-", C::NonNegative}, s.materials,
                           [](M& m) -> double& { return m.friction; }});
    visit(Field<M, double>{{"materialDensity", T::Materials, "kg/m^3", C::Positive}, s.materials,
                           [](M& m) -> double& { return m.density; }});
    visit(Field<M, double>{{"materialNormalRestitution", T::Materials, "-", C::Positive}, s.materials,
                           [](M& m) -> double& { return m.normalRestitution; }});
    visit(Field<M, double>{{"materialShearRestitution", T::Materials, "-", C::Positive}, s.materials,
                           [](M& m) -> double& { return m.shearRestitution; }});

    // spheres (radius first: it gives the row count)
    visit(Column<double>{{"radius", T::Spheres, "m", C::Positive}, s.radius});
    visit(Column<Vec3>{{"position", T::Spheres, "m"}, s.position});
    visit(Column<Vec3>{{"velocity", T::Spheres, "m/s"}, s.velocity});
    visit(Column<Vec3>{{"spin", T::Spheres, "rad/s"}, s.spin});
    visit(Column<Vec3>{{"force", T::Spheres, "N"}, s.force});
    visit(Column<Vec3>{{"torque", T::Spheres, "N m"}, s.torque});
    visit(Column<Vec3>{{"positionAtBuild", T::Spheres, "m"}, s.positionAtBuild});
    visit(Column<Vec3>{{"memberOffset", T::Spheres, "m"}, s.memberOffset});
    visit(Column<double>{{"mass", T::Spheres, "kg", C::Positive}, s.mass});
    visit(Column<double>{{"inverseMass", T::Spheres, "1/kg", C::NonNegative}, s.inverseMass});
    visit(Column<double>{{"inverseInertia", T::Spheres, "1/(kg m^2)", C::NonNegative}, s.inverseInertia});
    visit(Column<std::int32_t>{{"material", T::Spheres, "-", C::IndexOf, {}, T::Materials}, s.material});
    visit(Column<std::int32_t>{{"clump", T::Spheres, "-", C::IndexOrNone, {}, T::Clumps}, s.clump});
    visit(Column<std::int32_t>{{"group", T::Spheres, "-", C::Any}, s.group});
    visit(Column<std::uint8_t>{{"dofs", T::Spheres, "-", C::AtMost, {}, {}, FixAll}, s.dofs});
    visit(Column<Vec3>{{"previousVelocity", T::Spheres, "m/s", C::Finite, optional}, s.previousVelocity});
    visit(Column<Vec3>{{"previousSpin", T::Spheres, "rad/s", C::Finite, optional}, s.previousSpin});
    visit(Column<double>{{"energyFriction", T::Spheres, "J", C::Finite, optional}, s.accFriction});
    visit(Column<double>{{"energyDashpot", T::Spheres, "J", C::Finite, optional}, s.accDashpot});
    visit(Column<double>{{"energyBondBreak", T::Spheres, "J", C::Finite, optional}, s.accBondBreak});
    visit(Column<double>{{"energyDamping", T::Spheres, "J", C::Finite, optional}, s.accDamping});
    visit(Column<double>{{"energyBoundary", T::Spheres, "J", C::Finite, optional}, s.accBoundary});
    visit(Column<Vec3>{{"stepModeTranslation", T::Spheres, "-", C::Finite, optional}, s.stepModeTranslation});
    visit(Column<Vec3>{{"stepModeRotation", T::Spheres, "-", C::Finite, optional}, s.stepModeRotation});

    // clumps (mass first)
    visit(Column<double>{{"mass", T::Clumps, "kg", C::Positive}, s.clumpMass});
    visit(Column<Vec3>{{"position", T::Clumps, "m"}, s.clumpPosition});
    visit(Column<Vec3>{{"velocity", T::Clumps, "m/s"}, s.clumpVelocity});
    visit(Column<Vec3>{{"spin", T::Clumps, "rad/s"}, s.clumpSpin});
    visit(Column<Vec3>{{"angularMomentum", T::Clumps, "kg m^2/s"}, s.clumpAngularMomentum});
    visit(Column<Vec3>{{"principalInertia", T::Clumps, "kg m^2", C::Positive}, s.clumpInertia});
    visit(Column<Vec3>{{"force", T::Clumps, "N"}, s.clumpForce});
    visit(Column<Vec3>{{"torque", T::Clumps, "N m"}, s.clumpTorque});
    visit(Column<Vec3>{{"externalForce", T::Clumps, "N"}, s.clumpExternalForce});
    visit(Column<Vec3>{{"externalTorque", T::Clumps, "N m"}, s.clumpExternalTorque});
    visit(Column<Quat>{{"orientation", T::Clumps, "-"}, s.clumpOrientation});
    visit(Column<std::uint8_t>{{"dofs", T::Clumps, "-", C::AtMost, {}, {}, AllDofBits}, s.clumpDofs});
    visit(Column<std::int32_t>{{"firstMember", T::Clumps, "-", C::IndexOf, {}, T::Spheres}, s.clumpBegin});
    visit(Column<std::int32_t>{{"endMember", T::Clumps, "-", C::Any}, s.clumpEnd}); // checked with firstMember
    visit(Column<std::uint8_t>{{"mirrorCut", T::Clumps, "-", C::AtMost, {}, {}, 63}, s.clumpMirrorCut});
    visit(Column<double>{{"energyDamping", T::Clumps, "J"}, s.clumpDampingAcc});
    visit(Column<double>{{"energyWork", T::Clumps, "J"}, s.clumpWorkAcc});
    visit(Column<Vec3>{{"previousPosition", T::Clumps, "m", C::Finite, optional}, s.clumpPreviousPosition});
    visit(Column<Vec3>{{"previousVelocity", T::Clumps, "m/s", C::Finite, optional}, s.clumpPreviousVelocity});
    visit(Column<Quat>{{"previousOrientation", T::Clumps, "-", C::Finite, optional}, s.clumpPreviousOrientation});
    visit(Column<Vec3>{{"stepModeTranslation", T::Clumps, "-", C::Finite, optional}, s.clumpStepModeTranslation});
    visit(Column<Vec3>{{"stepModeRotation", T::Clumps, "-", C::Finite, optional}, s.clumpStepModeRotation});

    // bonds
    using B = Bond;
    visit(Field<B, std::int32_t>{{"sphereI", T::Bonds, "-", C::IndexOf, {}, T::Spheres}, s.bonds,
                                 [](B& b) -> std::int32_t& { return b.i; }});
    visit(Field<B, std::int32_t>{{"sphereJ", T::Bonds, "-", C::IndexOf, {}, T::Spheres}, s.bonds,
                                 [](B& b) -> std::int32_t& { return b.j; }});
    visit(Field<B, double>{{"normalStrength", T::Bonds, "N", C::Positive}, s.bonds,
                           [](B& b) -> double& { return b.strength.normal; }});
    visit(Field<B, double>{{"shearStrength", T::Bonds, "N", C::Positive}, s.bonds,
                           [](B& b) -> double& { return b.strength.shear; }});
    visit(Field<B, BondState>{{"state", T::Bonds, "-", C::AtMost, {}, {}, 2}, s.bonds,
                              [](B& b) -> BondState& { return b.state; }});

    // breaks
    using K = BondBreak;
    visit(Field<K, Vec3>{{"position", T::Breaks, "m"}, s.breaks, [](K& b) -> Vec3& { return b.position; }});
    visit(Field<K, double>{{"time", T::Breaks, "s"}, s.breaks, [](K& b) -> double& { return b.time; }});
    visit(Field<K, std::int64_t>{{"step", T::Breaks, "-", C::Any}, s.breaks,
                                 [](K& b) -> std::int64_t& { return b.step; }});
    visit(Field<K, std::int32_t>{{"bond", T::Breaks, "-", C::IndexOf, {}, T::Bonds}, s.breaks,
                                 [](K& b) -> std::int32_t& { return b.bond; }});
    visit(Field<K, std::int32_t>{{"sphereI", T::Breaks, "-", C::IndexOf, {}, T::Spheres}, s.breaks,
                                 [](K& b) -> std::int32_t& { return b.sphereI; }});
    visit(Field<K, std::int32_t>{{"sphereJ", T::Breaks, "-", C::IndexOf, {}, T::Spheres}, s.breaks,
                                 [](K& b) -> std::int32_t& { return b.sphereJ; }});
    visit(Field<K, std::int32_t>{{"group", T::Breaks, "-", C::Any}, s.breaks,
                                 [](K& b) -> std::int32_t& { return b.group; }});
    visit(Field<K, BondState>{{"mode", T::Breaks, "-", C::AtMost, {}, {}, 2}, s.breaks,
                              [](K& b) -> BondState& { return b.mode; }});
    visit(Field<K, double>{{"normalForce", T::Breaks, "N"}, s.breaks, [](K& b) -> double& { return b.normalForce; }});
    visit(Field<K, double>{{"shearForce", T::Breaks, "N"}, s.breaks, [](K& b) -> double& { return b.shearForce; }});

    // candidate pairs
    visit(Column<std::int32_t>{{"pairStart", T::PairRows, "-", C::RowStarts, {}, T::Pairs}, s.pairStart});
    visit(Column<std::int32_t>{{"j", T::Pairs, "-", C::IndexOf, {}, T::Spheres}, s.pairJ});
    visit(Column<Vec3>{{"force", T::Pairs, "N"}, s.pairForce});
    visit(Column<Vec3>{{"shear", T::Pairs, "N"}, s.pairShear});
    visit(Column<Vec3>{{"torqueOnJ", T::Pairs, "N m"}, s.pairTorqueJ});
    visit(Column<std::int32_t>{{"bond", T::Pairs, "-", C::IndexOrNone, {}, T::Bonds}, s.pairBond});
    visit(Column<std::int32_t>{{"touching", T::Pairs, "-", C::AtMost, {}, {}, 1}, s.pairTouching});
    visit(Column<double>{{"rootEffectiveMass", T::Pairs, "kg^0.5", C::NonNegative}, s.pairRootEffectiveMass});

    // wall contacts
    visit(Column<std::int32_t>{{"wallStart", T::WallRows, "-", C::RowStarts, {}, T::WallContacts}, s.wallStart});
    visit(Column<std::int32_t>{{"wallContactWall", T::WallContacts, "-", C::IndexOf, {}, T::Walls}, s.wallContactWall});
    visit(Column<std::int32_t>{{"wallContactFacet", T::WallContacts, "-", C::Any}, s.wallContactFacet});
    visit(Column<Vec3>{{"wallContactShear", T::WallContacts, "N"}, s.wallContactShear});
    visit(Column<Vec3>{{"wallContactForce", T::WallContacts, "N"}, s.wallContactForce});

    // mirror pairs
    visit(Column<std::int32_t>{{"mirrorI", T::MirrorPairs, "-", C::IndexOf, {}, T::Spheres}, s.mirrorI});
    visit(Column<std::int32_t>{{"mirrorJ", T::MirrorPairs, "-", C::IndexOf, {}, T::Spheres}, s.mirrorJ});
    visit(Column<std::uint8_t>{{"mirrorImage", T::MirrorPairs, "-", C::AtMost, {}, {}, 63}, s.mirrorImage});
    visit(Column<Vec3>{{"mirrorShear", T::MirrorPairs, "N"}, s.mirrorShear});
    visit(Column<Vec3>{{"mirrorForce", T::MirrorPairs, "N"}, s.mirrorForce});
    visit(Column<std::int32_t>{{"mirrorTouching", T::MirrorPairs, "-", C::AtMost, {}, {}, 1}, s.mirrorTouching});

    // walls (their facets are nested; the state file flattens them beside this table)
    using W = Wall;
    visit(Field<W, WallKind>{{"wallKind", T::Walls, "-", C::AtMost, {}, {}, 1}, s.walls,
                             [](W& w) -> WallKind& { return w.kind; }});
    visit(Field<W, std::string>{{"wallName", T::Walls, "-", C::Any}, s.walls, [](W& w) -> std::string& { return w.name; }});
    visit(Field<W, Vec3>{{"wallPoint", T::Walls, "m"}, s.walls, [](W& w) -> Vec3& { return w.point; }});
    visit(Field<W, Vec3>{{"wallNormal", T::Walls, "-"}, s.walls, [](W& w) -> Vec3& { return w.normal; }});
    visit(Field<W, std::string>{{"wallMaterialName", T::Walls, "-", C::Any}, s.walls,
                                [](W& w) -> std::string& { return w.material.name; }});
    visit(Field<W, double>{{"wallNormalStiffness", T::Walls, "N/m", C::Positive}, s.walls,
                           [](W& w) -> double& { return w.material.normalStiffness; }});
    visit(Field<W, double>{{"wallShearStiffness", T::Walls, "N/m", C::NonNegative}, s.walls,
                           [](W& w) -> double& { return w.material.shearStiffness; }});
    visit(Field<W, double>{{"wallFriction", T::Walls, "-", C::NonNegative}, s.walls,
                           [](W& w) -> double& { return w.material.friction; }});
    visit(Field<W, double>{{"wallNormalRestitution", T::Walls, "-", C::Positive}, s.walls,
                           [](W& w) -> double& { return w.material.normalRestitution; }});
    visit(Field<W, double>{{"wallShearRestitution", T::Walls, "-", C::Positive}, s.walls,
                           [](W& w) -> double& { return w.material.shearRestitution; }});
    visit(Field<W, Vec3>{{"wallVelocity", T::Walls, "m/s"}, s.walls, [](W& w) -> Vec3& { return w.velocity; }});
    visit(Field<W, bool>{{"wallServo", T::Walls, "-", C::Any}, s.walls, [](W& w) -> bool& { return w.servo; }});
    visit(Field<W, Vec3>{{"wallServoAxis", T::Walls, "-"}, s.walls, [](W& w) -> Vec3& { return w.servoAxis; }});
    visit(Field<W, double>{{"wallServoTarget", T::Walls, "N"}, s.walls,
                           [](W& w) -> double& { return w.servoTargetForce; }});
    visit(Field<W, double>{{"wallServoGain", T::Walls, "m/(N s)", C::NonNegative}, s.walls,
                           [](W& w) -> double& { return w.servoGain; }});
    visit(Field<W, double>{{"wallServoMaxSpeed", T::Walls, "m/s", C::NonNegative}, s.walls,
                           [](W& w) -> double& { return w.servoMaxSpeed; }});
    visit(Field<W, Vec3>{{"wallForce", T::Walls, "N"}, s.walls, [](W& w) -> Vec3& { return w.force; }});
    visit(Field<W, Vec3>{{"wallDisplacementSinceBuild", T::Walls, "m"}, s.walls,
                         [](W& w) -> Vec3& { return w.displacementSinceBuild; }});
    visit(Field<W, Vec3>{{"wallLastMove", T::Walls, "m"}, s.walls, [](W& w) -> Vec3& { return w.lastMove; }});
}

/// The same walk over a state that is only read. The visitor must not write through what it is given.
template <class Visit>
void forEachColumn(const State& s, Visit&& visit) {
    forEachColumn(const_cast<State&>(s), std::forward<Visit>(visit));
}


// ---- uniform access to the three kinds of column ----------------------------------------------------

template <class T>
std::size_t columnSize(const Column<T>& c) { return c.values.size(); }
template <class Row, class T>
std::size_t columnSize(const Field<Row, T>& c) { return c.rows.size(); }
template <class T>
std::size_t columnSize(const Value<T>&) { return 1; }

/// Element k of a column (k < columnSize).
template <class T>
const T& columnAt(const Column<T>& c, std::size_t k) { return c.values[k]; }
template <class Row, class T>
const T& columnAt(const Field<Row, T>& c, std::size_t k) { return c.at(c.rows[k]); }
template <class T>
const T& columnAt(const Value<T>& c, std::size_t) { return c.value; }

/// Replace a column's values. A Field grows or shrinks its records to the new length, so a reader must
/// check that the fields of one table agree in length before it assigns them.
template <class T>
void assignColumn(Column<T>& c, std::vector<T> values) { c.values = std::move(values); }
template <class Row, class T>
void assignColumn(Field<Row, T>& c, const std::vector<T>& values) {
    c.rows.resize(values.size());
    for (std::size_t k = 0; k < values.size(); ++k) c.at(c.rows[k]) = values[k];
}
template <class T>
void assignColumn(Value<T>& c, const std::vector<T>& values) { c.value = values.at(0); }

/// The zero of a column type (Eigen leaves its vectors uninitialised otherwise).
template <class T>
T zeroOf() {
    if constexpr (std::is_same_v<T, Vec3>) return Vec3::Zero();
    else if constexpr (std::is_same_v<T, Quat>) return Quat::Identity();
    else return T{};
}

/// Rows a table has in this state (the length its columns must have).
std::size_t tableRows(const State& state, Table table);

/// Throws InputError naming `source`, the table and the column when the state does not satisfy the
/// declaration: a column of the wrong length, an index outside its table, a value out of range, a
/// non-finite number. Called by Simulation::loadState and by the state-file reader.
void validateState(const State& state, const std::string& source = "state");

/// The state with only the spheres where keep[s] is true. A clump is kept or dropped whole (mixed masks
/// are an error); bonds, contacts and breaks that touch a dropped sphere go, indices are renumbered and
/// the contact history of what stays is kept.
State keepSpheres(const State& state, const std::vector<bool>& keep);

/// Empties the neighbour tables and the step limit's warm start, and marks the state unprepared: what a
/// state keeps when its spheres or walls change under it, so that nothing stale is saved or read.
void dropNeighbourTables(State& state);

/// Renumbers the spheres of a state without neighbour tables so that bodies near each other in space sit
/// near each other in memory: the bodies (a clump, a bonded cluster as consecutive free spheres of one
/// group, a free sphere) are put in Z-order of their centres, each keeping its members together and in
/// their order; the clumps follow their members. Bonds and break records are renumbered, groups and
/// everything else stay; stale neighbour tables of an unprepared state are dropped. Returns the old index of
/// each new sphere, for indices held outside the state.
/// A function of the state alone (a stable sort), so a run stays the same for any thread count.
std::vector<std::int32_t> spatialOrder(State& state);

/// The full scene that a model bounded by mirror planes (Settings::mirrorPlanes) stands for: every
/// sphere, clump, bond, break, wall and contact with its history copied through each combination of the
/// planes; the parts of a clump that planes cut (clumpMirrorCut) joined into one body; two planes on one
/// axis turned into a periodic axis of twice their distance. Copy k of particle group g is group
/// g + k (max group + 1); a cut body keeps its group. The energy ledger starts afresh. A state without
/// mirror planes comes back unchanged.
State mirroredToFull(const State& model);
/// As mirroredToFull, for the planes of `planes` only: the others stay mirror planes of the result, and a
/// clump they cut stays cut by them (the parts that the unfolded planes cut become one part). Both
/// planes of an axis or neither (together they are one periodic axis); InputError otherwise.
State unfoldMirrorPlanes(const State& model, unsigned planes);

/// Keep the clumps where keep[c] is true (every clump column; the spheres' clump index is renumbered,
/// members of dropped clumps become free spheres with clump -1).
void keepClumpRows(State& state, const std::vector<bool>& keep);
/// Append one row to every filled column of a table (zero values; the caller sets what it needs).
void appendRow(State& state, Table table);
/// Forget what the energy ledger carried (its optional columns); it starts afresh at the next step.
void clearLedger(State& state);
/// Give every column and record table back the capacity it does not use. A state built row by row
/// grows each column by doubling, so up to half of each could be slack: at 20 000 spheres that was
/// about 150 B a sphere of the benchmark's peak memory.
void shrinkToFit(State& state);

} // namespace bdem::core
