#pragma once
// Ballast particles as clusters of equal tangent spheres grown tetrahedrally.

#include "bdem/core/Types.h"

#include <utility>
#include <vector>

namespace bdem {
class Random;
}

namespace bdem::ballast {

using core::Vec3;

/// One particle shape, in its own frame with the centroid at the origin.
struct ClusterTemplate {
    std::vector<Vec3> centres;
    double radius = 0; ///< every member has this radius [m]
    std::vector<std::pair<int, int>> bonds; ///< tangent member pairs joined at creation
    double sieveSize = 0; ///< intermediate principal extent [m] (see sieveSizeOf)
    /// Solid volume: the members do not overlap, so it is the sum of the spheres.
    double volume() const;
    /// Radius of the smallest origin-centred sphere that holds the cluster.
    double boundingRadius() const;
};

/// Grow a cluster of `spheres` (>= 4) unit-radius spheres: four on a regular tetrahedron, then each new
/// sphere at the apex of a regular tetrahedron built on a randomly chosen face of three mutually
/// tangent members, on a side where it overlaps no member; so it touches those three and is bonded to
/// them. Faces with no free side are dropped. Centred on the centroid.
ClusterTemplate growCluster(int spheres, Random& rng);

/// The sieve size of a cluster: the extents along its principal axes (of the member centres), radius
/// included, sorted; the middle one. A square-mesh sieve passes a particle whose intermediate
/// dimension fits its aperture.
double sieveSizeOf(const std::vector<Vec3>& centres, double radius);

/// Scale a cluster so that its sieve size equals `size`.
void scaleToSieveSize(ClusterTemplate& cluster, double size);

/// Spheres per particle for a sieve size: linear from minSpheres at sizeMin to maxSpheres at sizeMax,
/// rounded, clamped to [minSpheres, maxSpheres].
int spheresForSize(double size, double sizeMin, double sizeMax, int minSpheres, int maxSpheres);

} // namespace bdem::ballast

#include "bdem/ballast/Materials.h"
#include "bdem/core/State.h"

namespace bdem::ballast {

struct SieveCurve;

struct ClusterRule {
    int minSpheres = 8;
    int maxSpheres = 50;
    double smallestSize = 0.016; ///< lower end of the interval below the first sieve [m]
    double sizeScale = 1.0;      ///< every particle size multiplied by this [-] (a fidelity knob)
};

/// Particles for `totalMass` of ballast drawn from the curve by mass (drawParticlesByMass), each grown
/// as a cluster with spheresForSize spheres and scaled to its drawn size.
std::vector<ClusterTemplate> generateClusters(const SieveCurve& curve, const ClusterRule& rule, double density,
                                              double totalMass, Random& rng);

/// The templates as an engine state to look at and to pass on: each laid out at its own grid site,
/// group = template index, bonded at its tangent pairs (so the engine checks that they touch).
core::State templatesToState(const std::vector<ClusterTemplate>& templates, const MaterialSet& materials);
/// The templates back from such a state (group = template index); sieve sizes from `sieveSizes`.
std::vector<ClusterTemplate> templatesFromState(const core::State& state, const std::vector<double>& sieveSizes);

} // namespace bdem::ballast
