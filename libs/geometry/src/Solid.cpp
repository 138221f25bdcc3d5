#include "bdem/geometry/Solid.h"

#include "bdem/base/Error.h"

#include <CGAL/AABB_face_graph_triangle_primitive.h>
#include <CGAL/AABB_traits.h>
#include <CGAL/AABB_tree.h>
#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/IO/polygon_soup_io.h>
#include <CGAL/Polygon_mesh_processing/orientation.h>
#include <CGAL/Polygon_mesh_processing/polygon_soup_to_polygon_mesh.h>
#include <CGAL/Side_of_triangle_mesh.h>
#include <CGAL/Surface_mesh.h>
#include <CGAL/boost/graph/helpers.h>

#include <algorithm>
#include <cmath>

namespace bdem::geometry {

namespace {
using Kernel = CGAL::Exact_predicates_inexact_constructions_kernel;
using Point = Kernel::Point_3;
using Mesh = CGAL::Surface_mesh<Point>;
using Primitive = CGAL::AABB_face_graph_triangle_primitive<Mesh>;
using Tree = CGAL::AABB_tree<CGAL::AABB_traits<Kernel, Primitive>>;
using Inside = CGAL::Side_of_triangle_mesh<Mesh, Kernel>;
namespace PMP = CGAL::Polygon_mesh_processing;

Vec3 toVec(const Point& p) { return Vec3(p.x(), p.y(), p.z()); }

/// Integrals over the solid by signed tetrahedra from the origin to each facet.
SolidMoments integrate(const std::vector<Vec3>& v, const std::vector<std::array<int, 3>>& t) {
    SolidMoments m;
    Vec3 first = Vec3::Zero();
    Mat3 second = Mat3::Zero(); // integral of x x^T
    for (const auto& f : t) {
        const Vec3 &a = v[f[0]], &b = v[f[1]], &c = v[f[2]];
        const double vol = a.dot(b.cross(c)) / 6.0;
        const Vec3 sum = a + b + c;
        m.volume += vol;
        first += vol * sum / 4.0;
        second += vol / 20.0 * (a * a.transpose() + b * b.transpose() + c * c.transpose() + sum * sum.transpose());
    }
    m.centroid = first / m.volume;
    const Mat3 central = second - m.volume * m.centroid * m.centroid.transpose();
    m.inertia = central.trace() * Mat3::Identity() - central;
    return m;
}
} // namespace

struct Solid::Impl {
    Mesh mesh;
    Tree tree;
    std::unique_ptr<Inside> inside;
    void build() {
        tree.rebuild(faces(mesh).first, faces(mesh).second, mesh);
        tree.accelerate_distance_queries();
        inside = std::make_unique<Inside>(tree);
    }
};

Solid::Solid(std::vector<Vec3> vertices, std::vector<std::array<int, 3>> triangles, const std::string& name)
    : impl_(std::make_unique<Impl>()), name_(name) {
    if (triangles.empty()) throw InputError(name + ": the surface has no triangles");
    for (const Vec3& p : vertices)
        if (!p.allFinite()) throw InputError(name + ": a vertex is not finite");
    std::vector<Point> points;
    for (const Vec3& p : vertices) points.emplace_back(p.x(), p.y(), p.z());
    std::vector<std::vector<std::size_t>> polygons;
    for (const auto& f : triangles) {
        for (int k : f)
            if (k < 0 || static_cast<std::size_t>(k) >= vertices.size())
                throw InputError(name + ": a triangle refers to vertex " + std::to_string(k) + " of " +
                                 std::to_string(vertices.size()));
        polygons.push_back({static_cast<std::size_t>(f[0]), static_cast<std::size_t>(f[1]), static_cast<std::size_t>(f[2])});
    }
    if (!PMP::is_polygon_soup_a_polygon_mesh(polygons))
        throw InputError(name + ": the triangles are not consistently oriented or not a manifold surface (an edge "
                                "is shared by more than two triangles, or two neighbours traverse it the same way)");
    PMP::polygon_soup_to_polygon_mesh(points, polygons, impl_->mesh);
    if (!CGAL::is_closed(impl_->mesh))
        throw InputError(name + ": the surface is not closed (it has boundary edges), so it bounds no solid");
    if (!PMP::is_outward_oriented(impl_->mesh)) {
        PMP::reverse_face_orientations(impl_->mesh);
        for (auto& f : triangles) std::swap(f[1], f[2]);
    }
    vertices_ = std::move(vertices);
    triangles_ = std::move(triangles);
    moments_ = integrate(vertices_, triangles_);
    if (!(moments_.volume > 0)) throw InputError(name + ": the surface encloses no volume");
    lower_ = upper_ = vertices_.front();
    for (const Vec3& p : vertices_) {
        lower_ = lower_.cwiseMin(p);
        upper_ = upper_.cwiseMax(p);
    }
    impl_->build();
}

Solid::~Solid() = default;

Solid::Solid(const Solid& other)
    : impl_(std::make_unique<Impl>()), vertices_(other.vertices_), triangles_(other.triangles_), name_(other.name_),
      moments_(other.moments_), lower_(other.lower_), upper_(other.upper_) {
    impl_->mesh = other.impl_->mesh;
    impl_->build();
}

Solid& Solid::operator=(const Solid& other) {
    if (this != &other) {
        Solid copy(other);
        std::swap(impl_, copy.impl_);
        vertices_ = other.vertices_;
        triangles_ = other.triangles_;
        name_ = other.name_;
        moments_ = other.moments_;
        lower_ = other.lower_;
        upper_ = other.upper_;
    }
    return *this;
}

bool Solid::contains(const Vec3& p) const {
    return (*impl_->inside)(Point(p.x(), p.y(), p.z())) != CGAL::ON_UNBOUNDED_SIDE;
}

double Solid::distanceToSurface(const Vec3& p) const {
    return std::sqrt(impl_->tree.squared_distance(Point(p.x(), p.y(), p.z())));
}

Vec3 Solid::nearestFacetNormal(const Vec3& p) const {
    const auto [point, face] = impl_->tree.closest_point_and_primitive(Point(p.x(), p.y(), p.z()));
    (void)point;
    const auto n = PMP::compute_face_normal(face, impl_->mesh);
    return Vec3(n.x(), n.y(), n.z());
}

Solid Solid::transformed(const Mat3& rotation, const Vec3& translation) const {
    std::vector<Vec3> moved;
    moved.reserve(vertices_.size());
    for (const Vec3& p : vertices_) moved.push_back(rotation * p + translation);
    return Solid(std::move(moved), triangles_, name_);
}

Solid readSolid(const std::filesystem::path& file) {
    const std::string name = file.string();
    if (!std::filesystem::exists(file)) throw InputError(name + ": the mesh file does not exist");
    std::string ext = file.extension().string();
    std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return std::tolower(c); });
    if (ext != ".off" && ext != ".stl")
        throw InputError(name + ": unknown mesh format '" + ext + "'; allowed: .off, .stl");
    std::vector<Point> points;
    std::vector<std::vector<std::size_t>> polygons;
    if (!CGAL::IO::read_polygon_soup(name, points, polygons) || points.empty())
        throw InputError(name + ": cannot read a triangle mesh from it (not valid " + ext.substr(1) + ")");
    std::vector<Vec3> vertices;
    for (const Point& p : points) vertices.push_back(toVec(p));
    std::vector<std::array<int, 3>> triangles;
    for (const auto& poly : polygons) {
        if (poly.size() < 3) throw InputError(name + ": a face has fewer than three vertices");
        // fans of larger faces (OFF allows polygons)
        for (std::size_t k = 1; k + 1 < poly.size(); ++k)
            triangles.push_back({static_cast<int>(poly[0]), static_cast<int>(poly[k]), static_cast<int>(poly[k + 1])});
    }
    if (ext == ".stl") {
        // STL repeats the vertices of every triangle: merge equal points so neighbours share edges
        std::vector<int> map(vertices.size());
        std::vector<Vec3> unique;
        std::vector<std::size_t> order(vertices.size());
        for (std::size_t k = 0; k < order.size(); ++k) order[k] = k;
        std::sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) {
            return std::lexicographical_compare(vertices[a].data(), vertices[a].data() + 3, vertices[b].data(),
                                                vertices[b].data() + 3);
        });
        for (std::size_t k = 0; k < order.size(); ++k) {
            if (k == 0 || vertices[order[k]] != vertices[order[k - 1]]) unique.push_back(vertices[order[k]]);
            map[order[k]] = static_cast<int>(unique.size()) - 1;
        }
        for (auto& t : triangles)
            for (int& k : t) k = map[k];
        vertices = std::move(unique);
    }
    return Solid(std::move(vertices), std::move(triangles), name);
}

Solid boxSolid(const Vec3& lo, const Vec3& hi, const std::string& name) {
    if (!((hi - lo).minCoeff() > 0)) throw InputError(name + ": a box needs positive extent in x, y and z");
    std::vector<Vec3> v;
    for (int k = 0; k < 8; ++k)
        v.emplace_back(k & 1 ? hi.x() : lo.x(), k & 2 ? hi.y() : lo.y(), k & 4 ? hi.z() : lo.z());
    // outward faces: two triangles each
    const std::vector<std::array<int, 3>> t = {{0, 2, 1}, {1, 2, 3}, {4, 5, 6}, {5, 7, 6}, {0, 1, 4}, {1, 5, 4},
                                               {2, 6, 3}, {3, 6, 7}, {0, 4, 2}, {2, 4, 6}, {1, 3, 5}, {3, 7, 5}};
    return Solid(std::move(v), t, name);
}

Solid profileSolid(const std::vector<ProfileStation>& stations, const std::string& name) {
    if (stations.size() < 2) throw InputError(name + ": a profile needs at least two stations");
    for (std::size_t k = 0; k < stations.size(); ++k) {
        const ProfileStation& s = stations[k];
        if (!(s.baseWidth > 0 && s.topWidth > 0 && s.height > 0))
            throw InputError(name + ": widths and height must be positive at x = " + std::to_string(s.x));
        if (k > 0 && !(s.x > stations[k - 1].x))
            throw InputError(name + ": the profile stations must increase in x (check the lengths that define them)");
    }
    // four corners per station: base -y, base +y, top +y, top -y (counter-clockwise seen from +x)
    std::vector<Vec3> v;
    for (const ProfileStation& s : stations) {
        v.emplace_back(s.x, -0.5 * s.baseWidth, 0.0);
        v.emplace_back(s.x, 0.5 * s.baseWidth, 0.0);
        v.emplace_back(s.x, 0.5 * s.topWidth, s.height);
        v.emplace_back(s.x, -0.5 * s.topWidth, s.height);
    }
    std::vector<std::array<int, 3>> t;
    for (std::size_t k = 0; k + 1 < stations.size(); ++k) {
        const int a = static_cast<int>(4 * k), b = a + 4;
        for (int e = 0; e < 4; ++e) {
            const int e1 = (e + 1) % 4;
            // The side quads are twisted where the height changes; a fan about the quad's centre keeps
            // the mesh mirror-symmetric in y (one diagonal would tilt the centroid to one side).
            const int centre = static_cast<int>(v.size());
            v.push_back(0.25 * (v[a + e] + v[a + e1] + v[b + e] + v[b + e1]));
            t.push_back({a + e, b + e, centre});
            t.push_back({b + e, b + e1, centre});
            t.push_back({b + e1, a + e1, centre});
            t.push_back({a + e1, a + e, centre});
        }
    }
    const int last = static_cast<int>(4 * (stations.size() - 1));
    t.push_back({0, 1, 2});
    t.push_back({0, 2, 3});
    t.push_back({last, last + 2, last + 1});
    t.push_back({last, last + 3, last + 2});
    return Solid(std::move(v), std::move(t), name);
}

} // namespace bdem::geometry
