#pragma once
// The sleeper: its solid (type III profile or a mesh), its rigid clump of spheres, how it is recorded in
// a stage so later tools find it, and the contacts on its faces (base, crib faces, ends).
//
// Frame of the sleeper solid as built: x along the sleeper, y across it, base at z = 0, centred on
// x = y = 0. It is placed with its base at the design level, centred on the model slice.

#include "bdem/core/Simulation.h"
#include "bdem/geometry/Solid.h"

#include <map>
#include <string>
#include <vector>

namespace bdem::ballast {

using core::Vec3;

/// Type III concrete sleeper by its profile (defaults: TB/T 2190 type III, read as documented in
/// doc/case.md).
struct SleeperProfile {
    double length = 2.6;          ///< [m]
    double railSeatHeight = 0.23; ///< height at the rail seats [m]
    double centreHeight = 0.185;  ///< height at the centre [m]
    double baseWidth = 0.32;      ///< [m]
    double topWidth = 0.2;        ///< [m]
    double railSeat = 0.75;       ///< |x| of the rail seat centres [m]
    double centreLength = 0.6;    ///< length of the centre part at centreHeight [m]
    double fastenerOffset = 0.12; ///< |x| of each fastener from its rail seat centre [m]
};

/// The profile as a solid (base at z = 0); InputError naming `where` when the lengths do not fit.
geometry::Solid sleeperSolid(const SleeperProfile& profile, const std::string& where);
/// The four fastener points on the top at the rail seats, in the solid's frame.
std::vector<Vec3> fastenerPoints(const SleeperProfile& profile);

/// Sphere centres of a regular arrangement filling the solid: spheres of `radius` on a lattice of
/// spacing `spacing` (in sphere diameters; 1 = tangent), every sphere inside the solid, the lowest layer
/// resting on the base plane z = lower.z and the outermost ones touching the ends and sides at the base.
/// `noneOnTheCentreline`: an even number of columns along x, so that no sphere sits on the solid's middle
/// across x (a model mirrored there keeps the spheres on one side; one on the plane would be half in each
/// half); `noneOnTheMidPlane`: the same along y.
std::vector<Vec3> sleeperSphereCentres(const geometry::Solid& solid, double radius, double spacing,
                                       bool noneOnTheCentreline = false, bool noneOnTheMidPlane = false);

/// Where the sleeper is in a state, and its solid and fasteners as they were when it was built.
struct SleeperRecord {
    int clump = -1;
    double sphereRadius = 0;
    std::vector<Vec3> vertices; ///< solid vertices at creation (world frame)
    std::vector<std::array<int, 3>> triangles;
    std::vector<Vec3> fasteners; ///< at creation (world frame)
    Vec3 centroidAtCreation = Vec3::Zero();
    core::Quat orientationAtCreation = core::Quat::Identity();
    double designLevel = 0; ///< base level it was seated at [m]

    /// Map a point given at creation to where it is now (the clump moved rigidly).
    Vec3 current(const Vec3& atCreation, const Vec3& centroid, const core::Quat& orientation) const;
    geometry::Solid solid(const core::State& state) const;
    /// The solid with the clump at `centroid` and `orientation`.
    geometry::Solid solidAt(const Vec3& centroid, const core::Quat& orientation) const;
    std::vector<Vec3> currentFasteners(const core::State& state) const;
    /// Lowest point of the solid now.
    double baseLevel(const core::State& state) const;
    /// The speed of the solid's fastest point with the clump at `centroid` and `orientation`, moving at
    /// `velocity` and spinning at `spin`. Exact: a rigid body's point speed |v + w x r| is convex in the
    /// point, so over the solid it peaks at one of its vertices.
    double fastestPointSpeed(const Vec3& centroid, const core::Quat& orientation, const Vec3& velocity, const Vec3& spin) const;
};

void storeSleeper(const SleeperRecord& record, std::map<std::string, std::vector<double>>& numbers);

/// The whole scene of a model mirrored at the centreline (core::mirroredToFull) and its sleeper record:
/// the whole sleeper's clump, both rail seats' fasteners, and the frame at creation of the joined body.
/// A state without mirror planes comes back as it is.
std::pair<core::State, SleeperRecord> wholeScene(const core::State& model, const SleeperRecord& sleeper);
/// As wholeScene, unfolding only the mirror planes of `planes` (core::unfoldMirrorPlanes): the sleeper
/// stays cut by the others.
std::pair<core::State, SleeperRecord> unfoldScene(const core::State& model, const SleeperRecord& sleeper, unsigned planes);
/// InputError naming `where` when the stage holds no sleeper.
SleeperRecord loadSleeper(const std::map<std::string, std::vector<double>>& numbers, const std::string& where);

/// Faces of the sleeper as the lateral resistance is split (ARCHITECTURE.md section 6).
enum class SleeperFace { Base = 0, Crib = 1, Shoulder = 2, Top = 3 };
const char* faceName(SleeperFace face);

struct SleeperContact {
    Vec3 point;     ///< contact point [m]
    Vec3 force;     ///< force of the ballast on the sleeper [N]
    SleeperFace face;
    int ballastSphere = -1;
};

/// Touching ballast-sleeper contacts with the face each acts on (the face of the solid nearest the
/// contact point, by its normal: base -z, crib faces +-y, end faces +-x, top +z).
std::vector<SleeperContact> sleeperContacts(const core::Simulation& sim, const SleeperRecord& record);

/// Base support along the sleeper, in bins of x.
struct SupportBin {
    double x0 = 0, x1 = 0;
    int contacts = 0;
    double verticalForce = 0; ///< ballast on the sleeper base, upward positive [N]
};
struct BaseSupport {
    std::vector<SupportBin> bins;
    double coverage = 0;          ///< fraction of the bins with at least one base contact [-]
    double unsupportedLength = 0; ///< total length of bins without a base contact [m]
};
BaseSupport baseSupport(const std::vector<SleeperContact>& contacts, double xMin, double xMax, double bin);

} // namespace bdem::ballast
