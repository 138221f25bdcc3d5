#include "bdem/geometry/Polygon.h"

#include "bdem/base/Error.h"

#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Polygon_2.h>

#include <cmath>
#include <limits>

namespace bdem::geometry {

using Kernel = CGAL::Exact_predicates_inexact_constructions_kernel;
using CgalPolygon = CGAL::Polygon_2<Kernel>;

struct Polygon::Impl {
    CgalPolygon polygon;
};

Polygon::Polygon(std::vector<Vec2> vertices, const std::string& name) : impl_(std::make_unique<Impl>()) {
    if (vertices.size() < 3)
        throw InputError(name + ": a polygon needs at least three vertices, got " + std::to_string(vertices.size()));
    for (const Vec2& v : vertices) {
        if (!v.allFinite()) throw InputError(name + ": a vertex is not finite");
        impl_->polygon.push_back(Kernel::Point_2(v.x(), v.y()));
    }
    if (!impl_->polygon.is_simple())
        throw InputError(name + ": the outline crosses itself (check the dimensions that define it)");
    if (impl_->polygon.orientation() == CGAL::CLOCKWISE) {
        impl_->polygon.reverse_orientation();
        std::reverse(vertices.begin(), vertices.end());
    }
    vertices_ = std::move(vertices);
}

Polygon::~Polygon() = default;
Polygon::Polygon(const Polygon& other) : impl_(std::make_unique<Impl>(*other.impl_)), vertices_(other.vertices_) {}
Polygon& Polygon::operator=(const Polygon& other) {
    impl_ = std::make_unique<Impl>(*other.impl_);
    vertices_ = other.vertices_;
    return *this;
}

bool Polygon::contains(const Vec2& p) const {
    return impl_->polygon.bounded_side(Kernel::Point_2(p.x(), p.y())) != CGAL::ON_UNBOUNDED_SIDE;
}

double Polygon::area() const { return std::abs(CGAL::to_double(impl_->polygon.area())); }

std::pair<double, double> Polygon::verticalExtent(double x) const {
    double lo = std::numeric_limits<double>::infinity(), hi = -lo;
    const std::size_t n = vertices_.size();
    for (std::size_t k = 0; k < n; ++k) {
        const Vec2 &a = vertices_[k], &b = vertices_[(k + 1) % n];
        if ((x < std::min(a.x(), b.x())) || (x > std::max(a.x(), b.x()))) continue;
        if (a.x() == b.x()) {
            lo = std::min({lo, a.y(), b.y()});
            hi = std::max({hi, a.y(), b.y()});
            continue;
        }
        const double y = a.y() + (b.y() - a.y()) * (x - a.x()) / (b.x() - a.x());
        lo = std::min(lo, y);
        hi = std::max(hi, y);
    }
    if (!(lo <= hi)) return {NAN, NAN};
    return {lo, hi};
}

double Polygon::distanceToBoundary(const Vec2& p) const {
    double best = std::numeric_limits<double>::infinity();
    const std::size_t n = vertices_.size();
    for (std::size_t k = 0; k < n; ++k) {
        const Vec2 &a = vertices_[k], &b = vertices_[(k + 1) % n];
        const Vec2 ab = b - a;
        const double t = std::clamp((p - a).dot(ab) / ab.squaredNorm(), 0.0, 1.0);
        best = std::min(best, (a + t * ab - p).norm());
    }
    return best;
}

} // namespace bdem::geometry
