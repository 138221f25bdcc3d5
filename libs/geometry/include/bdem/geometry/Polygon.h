#pragma once
// A simple polygon in a plane with exact inside tests (CGAL predicates behind a plain interface).

#include <Eigen/Core>

#include <memory>
#include <vector>

namespace bdem::geometry {

using Vec2 = Eigen::Vector2d;

class Polygon {
public:
    /// Vertices in order (either orientation); throws InputError when the polygon is not simple or has
    /// fewer than three vertices. `name` goes into the error message.
    Polygon(std::vector<Vec2> vertices, const std::string& name);
    ~Polygon();
    Polygon(const Polygon&);
    Polygon& operator=(const Polygon&);

    /// Strictly inside or on the boundary.
    bool contains(const Vec2& p) const;
    double area() const;
    /// Counter-clockwise vertices.
    const std::vector<Vec2>& vertices() const { return vertices_; }
    /// Lowest and highest y of the boundary at abscissa x (NaN when x is outside the polygon's span);
    /// for a polygon that is y-monotone in each vertical line, the section's floor and surface.
    std::pair<double, double> verticalExtent(double x) const;
    /// Distance from p to the boundary.
    double distanceToBoundary(const Vec2& p) const;

private:
    struct Impl;
    std::unique_ptr<Impl> impl_;
    std::vector<Vec2> vertices_;
};

} // namespace bdem::geometry
