#pragma once
// A closed, outward-oriented triangle mesh as a solid: exact inside tests and distances (CGAL AABB tree
// behind a plain interface), and its volume, centroid and inertia from the divergence theorem.
//
// The sleeper is such a solid (built from its profile keys or read from OFF/STL), and so are void
// regions; both are checked closed and consistently oriented when they are made.

#include <Eigen/Core>
#include <Eigen/Geometry>

#include <array>
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

namespace bdem::geometry {

using Vec3 = Eigen::Vector3d;
using Mat3 = Eigen::Matrix3d;

/// Volume integrals of a solid of unit density.
struct SolidMoments {
    double volume = 0;             ///< [m^3]
    Vec3 centroid = Vec3::Zero();  ///< [m]
    Mat3 inertia = Mat3::Zero();   ///< inertia tensor about the centroid per unit density [m^5]
};

class Solid {
public:
    /// Throws InputError naming `name` when the triangles do not bound a closed, consistently and
    /// outward oriented surface (a reversed mesh is accepted and flipped).
    Solid(std::vector<Vec3> vertices, std::vector<std::array<int, 3>> triangles, const std::string& name);
    ~Solid();
    Solid(const Solid&);
    Solid& operator=(const Solid&);

    /// Inside or on the boundary.
    bool contains(const Vec3& p) const;
    /// Distance from p to the surface (either side).
    double distanceToSurface(const Vec3& p) const;
    /// Outward normal of the facet nearest to p.
    Vec3 nearestFacetNormal(const Vec3& p) const;
    const SolidMoments& moments() const { return moments_; }
    Vec3 lower() const { return lower_; }
    Vec3 upper() const { return upper_; }
    const std::vector<Vec3>& vertices() const { return vertices_; }
    const std::vector<std::array<int, 3>>& triangles() const { return triangles_; }
    const std::string& name() const { return name_; }

    /// The same solid moved rigidly: x -> rotation * x + translation.
    Solid transformed(const Mat3& rotation, const Vec3& translation) const;

private:
    struct Impl;
    std::unique_ptr<Impl> impl_;
    std::vector<Vec3> vertices_;
    std::vector<std::array<int, 3>> triangles_;
    std::string name_;
    SolidMoments moments_;
    Vec3 lower_, upper_;
};

/// A closed mesh from an OFF or STL file (by extension); InputError naming the file when it cannot be
/// read, is not a closed manifold surface or is inconsistently oriented.
Solid readSolid(const std::filesystem::path& file);

/// An axis-aligned box.
Solid boxSolid(const Vec3& lower, const Vec3& upper, const std::string& name);

/// A prism along x whose cross-section (in y-z) is a trapezoid standing on z = 0, symmetric about y = 0,
/// with base width, top width and height given at stations x_0 < x_1 < ... (linear in between). The
/// shape of a concrete sleeper described by its profile.
struct ProfileStation {
    double x = 0, baseWidth = 0, topWidth = 0, height = 0;
};
Solid profileSolid(const std::vector<ProfileStation>& stations, const std::string& name);

} // namespace bdem::geometry
