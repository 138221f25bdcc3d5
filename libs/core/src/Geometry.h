#pragma once
// Small geometric helpers shared by the neighbour search and the force kernels.

#include "bdem/core/Simulation.h"
#include "bdem/core/Types.h"

#include <array>

namespace bdem::core::detail {

/// The closest point of a triangle to a point, and whether it lies inside the face (not on an edge or a
/// vertex, where another facet of the same mesh may be the one the sphere really touches).
struct FacetPoint {
    Vec3 point;
    bool onFace;
};

/// Closest point of triangle (a, b, c) to p (Ericson, Real-Time Collision Detection, 5.1.5).
inline FacetPoint closestPointOnFacet(const Vec3& p, const std::array<Vec3, 3>& t) {
    const Vec3& a = t[0];
    const Vec3& b = t[1];
    const Vec3& c = t[2];
    const Vec3 ab = b - a, ac = c - a, ap = p - a;
    const double d1 = ab.dot(ap), d2 = ac.dot(ap);
    if (d1 <= 0 && d2 <= 0) return {a, false};
    const Vec3 bp = p - b;
    const double d3 = ab.dot(bp), d4 = ac.dot(bp);
    if (d3 >= 0 && d4 <= d3) return {b, false};
    const double vc = d1 * d4 - d3 * d2;
    if (vc <= 0 && d1 >= 0 && d3 <= 0) return {a + (d1 / (d1 - d3)) * ab, false};
    const Vec3 cp = p - c;
    const double d5 = ab.dot(cp), d6 = ac.dot(cp);
    if (d6 >= 0 && d5 <= d6) return {c, false};
    const double vb = d5 * d2 - d1 * d6;
    if (vb <= 0 && d2 >= 0 && d6 <= 0) return {a + (d2 / (d2 - d6)) * ac, false};
    const double va = d3 * d6 - d5 * d4;
    if (va <= 0 && (d4 - d3) >= 0 && (d5 - d6) >= 0) return {b + ((d4 - d3) / ((d4 - d3) + (d5 - d6))) * (c - b), false};
    const double denom = 1.0 / (va + vb + vc);
    return {a + ab * (vb * denom) + ac * (vc * denom), true};
}

inline Vec3 closestPointOnTriangle(const Vec3& p, const std::array<Vec3, 3>& t) { return closestPointOnFacet(p, t).point; }

/// Contact geometry of a sphere against wall facet or plane: unit normal from sphere centre towards the
/// wall and the centre-to-surface distance.
struct WallGeometry {
    Vec3 normal;
    double distance;
    bool onFace = true; ///< false: a mesh facet's edge or vertex
};

/// Where sphere centre x meets a plane wall or facet `facet` of a mesh wall.
inline WallGeometry wallContactGeometry(const Wall& wall, int facet, const Vec3& x) {
    if (wall.kind == WallKind::Plane) return {-wall.normal, (x - wall.point).dot(wall.normal), true};
    const FacetPoint closest = closestPointOnFacet(x, wall.facets[facet]);
    const Vec3 d = closest.point - x;
    const double distance = d.norm();
    return {distance > 0 ? Vec3(d / distance) : Vec3(-wall.normal), distance, closest.onFace};
}

} // namespace bdem::core::detail
