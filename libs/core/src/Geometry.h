#pragma once
// Small geometric helpers shared by the neighbour search and the force kernels.

#include "bdem/core/Simulation.h"
#include "bdem/core/Types.h"

#include <array>

namespace bdem::core::detail {

/// Closest point of triangle (a, b, c) to p (Ericson, Real-Time Collision Detection, 5.1.5).
inline Vec3 closestPointOnTriangle(const Vec3& p, const std::array<Vec3, 3>& t) {
    const Vec3& a = t[0];
    const Vec3& b = t[1];
    const Vec3& c = t[2];
    const Vec3 ab = b - a, ac = c - a, ap = p - a;
    const double d1 = ab.dot(ap), d2 = ac.dot(ap);
    if (d1 <= 0 && d2 <= 0) return a;
    const Vec3 bp = p - b;
    const double d3 = ab.dot(bp), d4 = ac.dot(bp);
    if (d3 >= 0 && d4 <= d3) return b;
    const double vc = d1 * d4 - d3 * d2;
    if (vc <= 0 && d1 >= 0 && d3 <= 0) return a + (d1 / (d1 - d3)) * ab;
    const Vec3 cp = p - c;
    const double d5 = ab.dot(cp), d6 = ac.dot(cp);
    if (d6 >= 0 && d5 <= d6) return c;
    const double vb = d5 * d2 - d1 * d6;
    if (vb <= 0 && d2 >= 0 && d6 <= 0) return a + (d2 / (d2 - d6)) * ac;
    const double va = d3 * d6 - d5 * d4;
    if (va <= 0 && (d4 - d3) >= 0 && (d5 - d6) >= 0) return b + ((d4 - d3) / ((d4 - d3) + (d5 - d6))) * (c - b);
    const double denom = 1.0 / (va + vb + vc);
    return a + ab * (vb * denom) + ac * (vc * denom);
}

/// Contact geometry of a sphere against wall facet or plane: unit normal from sphere centre towards the
/// wall and the centre-to-surface distance.
struct WallGeometry {
    Vec3 normal;
    double distance;
};

/// Where sphere centre x meets a plane wall or facet `facet` of a mesh wall.
inline WallGeometry wallContactGeometry(const Wall& wall, int facet, const Vec3& x) {
    if (wall.kind == WallKind::Plane) return {-wall.normal, (x - wall.point).dot(wall.normal)};
    const Vec3 d = closestPointOnTriangle(x, wall.facets[facet]) - x;
    const double distance = d.norm();
    return {distance > 0 ? Vec3(d / distance) : Vec3(-wall.normal), distance};
}

} // namespace bdem::core::detail
