#pragma once
// Placing the sleeper on a packed bed, and removing ballast from under it (the support cases).
//
// placeSleeper: the particles in the sleeper's place go whole (centroid in the solid, or any sphere in
// it); the sleeper becomes one rigid clump (mass, centroid and inertia of the solid) at its design level,
// or as much higher as the ballast that stays reaches into it; cribs and shoulders are filled
// to the full section with clusters of the same gradation: dropped as rigid particles at scaled density
// onto a height map of what is there (old bed and sleeper held), settled, trimmed to the section by
// centroid, unloaded to the real weight, turned into bonded clusters; then everything relaxes together
// at the real density to the ratio criterion, the sleeper free to seat itself.
//
// voidSleeper: the clusters chosen by the removal rule in each void region go; the bed relaxes with
// the sleeper held or free.

#include "bdem/ballast/BedPacking.h"
#include "bdem/ballast/Sleeper.h"

#include <limits>

namespace bdem::ballast {

/// Which particles a region takes: those whose mass centroid lies in it, or those with any part of a
/// sphere in it.
enum class RemovalRule { Centroid, AnySphere };

/// How a bed relaxes to the ratio criterion (both tools).
/// A setting that the caller must give (NaN until then).
inline constexpr double kUnset = std::numeric_limits<double>::quiet_NaN();
/// Throws std::logic_error naming `what` when value is still kUnset (a caller forgot to pass it on).
void requireSet(double value, const char* what);

/// The numbers have no defaults here: the tools' dictionaries declare them (relax.* keys), and a value
/// left unset is refused by the library (requireSet), so a default cannot live in two places.
struct RelaxSettings {
    bool rigid = true; ///< as rigid particles, then the bonds settle; else bonded throughout
    double stepFactor = kUnset; ///< density scaling of the main phase for a step up to this many times longer
    double timeStepSafety = kUnset;
    double damping = kUnset;
    double ratio = kUnset;
    double maxTime = kUnset; ///< [s]
    /// at rest also by creep (PhaseControl::creepSpeed: the mass centre sinking slower than creepSpeed over
    /// two windows of creepWindow with the ratio below creepRatio); 0: the ratio only [m/s]
    double creepSpeed = 0.0;
    double creepWindow = 0.05; ///< [s]
    double creepRatio = 0.05;
    int checkInterval = 200;
    double kineticDecay = 0.01;
    int threads = 1;
    double progressInterval = 5.0;
};

struct SleeperPlacementSettings {
    RemovalRule removal = RemovalRule::Centroid;
    double sphereRadius = 0.02; ///< sleeper spheres [m]
    double sphereSpacing = 1.0; ///< lattice spacing in sphere diameters [-]
    double removalTolerance = 0.0; ///< anySphere: a sphere may reach this fraction of its radius into the solid [-]

    double densityScale = 100.0; ///< while filling [-]
    double overfill = 1.3;       ///< mass dropped / mass the fill region holds at the bed's solid fraction [-]
    double fillDamping = 0.7;
    double fillRatio = 0.05;
    double fillMaxTime = 1.0; ///< [s]

    bool sleeperFree = true; ///< in the final relaxation
    /// the final relaxation ends only once no point of a free sleeper moves faster than this; 0: the bed's
    /// criteria alone [m/s]
    double sleeperSpeed = 1e-3;
    RelaxSettings relax;     ///< also the step, checks and threads of the filling
    /// checks between checkpoints within the fill and a bonded relaxation (one at every phase end too); 0: only those
    int checkpointEvery = 100;
};

struct SleeperPlacementResult {
    core::State state;
    SleeperRecord sleeper;
    std::size_t sleeperSpheres = 0;
    double sleeperMass = 0, sleeperVolume = 0;
    std::size_t clustersRemoved = 0, clustersAdded = 0, clustersDropped = 0;
    double massRemoved = 0, massAdded = 0; ///< [kg]
    double startLevel = 0;     ///< base level it was built at: design, or higher on ballast that stays [m]
    double seatingLevel = 0;   ///< base level after the relaxation [m]
    double sleeperSpeed = 0;   ///< the fastest point of the sleeper after the relaxation [m/s]
    std::size_t bondsBrokenWhileRelaxing = 0;
    std::vector<PhaseReport> phases;
};

/// Throws InputError when `solidInOwnFrame` (base at z = 0, centred), at its design place (base at the
/// section's thickness, centred on the bay), does not fit the section: wider than the bay along the track
/// or longer than the bed top. It needs no bed, so a tool can check a case before hours of work on it.
void requireSleeperFits(const geometry::Solid& solidInOwnFrame, const geometry::BedSection& section);

/// `solid` and `fasteners` are in the sleeper's own frame (base at z = 0, centred); it is placed with
/// its base at the section's thickness, centred on the slice. Throws InputError when it does not fit
/// the bed, NumericalError when the relaxation does not converge. With checkpoints.sink, checkpoints
/// in and after the fill and the relaxation; from one, the placement goes on (everything before the
/// fill's first step is made again, and draws the same numbers) and ends bit-identical.
SleeperPlacementResult placeSleeper(const core::State& bed, const std::vector<ClusterTemplate>& templates,
                                    const geometry::BedSection& section, const MaterialSet& materials,
                                    const geometry::Solid& solid, const std::vector<Vec3>& fasteners,
                                    const SleeperPlacementSettings& settings, Random& rng,
                                    const StageCheckpoints& checkpoints = {});

/// A void region under the sleeper.
struct VoidRegion {
    std::string name;
    geometry::Solid solid;
};

/// The regions of a named support case: normal (none), endsHanging, middleHanging,
/// endsAndMiddleHanging (paper Fig. 6, lengths scaled so they add up to unsupportedLength: ends 1/2
/// each, middle 1; ends 1/4 each plus middle 1/2). Boxes spanning `width` across the sleeper (0: its
/// base width) from `depth` below its base up to one sleeper-sphere radius above it (ballast nestled
/// between the sleeper's spheres goes too). InputError listing the names for an unknown one.
std::vector<VoidRegion> namedVoids(const std::string& caseName, double unsupportedLength, double depth, double width,
                                   const SleeperRecord& sleeper, const core::State& state);
const std::vector<std::string>& supportCaseNames();

/// Throws InputError naming the region and the reason when it does not lie under the sleeper or reaches
/// outside the bed.
void checkVoid(const VoidRegion& region, const SleeperRecord& sleeper, const core::State& state,
               const geometry::BedSection& section);

struct VoidSettings {
    RemovalRule rule = RemovalRule::AnySphere;
    bool sleeperHeld = true;
    int maxPasses = 4; ///< relaxations that may end with particles back in a void
    RelaxSettings relax;
    /// checks between checkpoints within a bonded relaxation (one at every phase end too); 0: only those
    int checkpointEvery = 100;
};

struct VoidResult {
    core::State state;
    std::vector<std::size_t> clustersRemoved; ///< per region
    std::vector<double> massRemoved;          ///< per region [kg]
    std::size_t spheresRemoved = 0;
    int passes = 0; ///< relaxations run
    std::size_t bondsBrokenWhileRelaxing = 0;
    std::vector<PhaseReport> phases;
};

/// Does sphere (x, r) reach into the solid?
bool sphereTouchesSolid(const geometry::Solid& solid, const Vec3& x, double r, double tolerance = 0.0);

VoidResult voidSleeper(const core::State& placed, const SleeperRecord& sleeper, const std::vector<VoidRegion>& regions,
                       const VoidSettings& settings,
                       const StageCheckpoints& checkpoints = {});

} // namespace bdem::ballast
