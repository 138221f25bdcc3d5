#include "bdem/core/MassProperties.h"

#include "bdem/base/Error.h"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <numbers>

namespace bdem::core {

PrincipalAxes principalAxes(const Mat3& inertia) {
    Eigen::SelfAdjointEigenSolver<Mat3> solver(inertia);
    PrincipalAxes result;
    result.moments = solver.eigenvalues();
    result.axes = solver.eigenvectors();
    if (result.axes.determinant() < 0) result.axes.col(2) *= -1.0;
    return result;
}

namespace {
/// Raw moments of a region about the origin: volume, first moments, second moments.
struct RawMoments {
    double volume = 0;
    Vec3 first = Vec3::Zero();
    Mat3 second = Mat3::Zero(); ///< integral of r r^T
};

MassProperties fromRawMoments(const RawMoments& raw, double density) {
    MassProperties props;
    props.volume = raw.volume;
    props.mass = density * raw.volume;
    props.centroid = raw.first / raw.volume;
    const Mat3 secondAboutCentroid =
        raw.second - raw.volume * props.centroid * props.centroid.transpose();
    props.inertia = density * (secondAboutCentroid.trace() * Mat3::Identity() - secondAboutCentroid);
    return props;
}
} // namespace

MassProperties sphereUnionMassProperties(const std::vector<Vec3>& centres, const std::vector<double>& radii,
                                         double density, double voxelSize) {
    if (centres.empty() || centres.size() != radii.size())
        throw InputError("sphere union: need one radius per centre and at least one sphere");
    requirePositive(density, "sphere union", "density");
    double rMin = INFINITY;
    Vec3 lo = Vec3::Constant(INFINITY), hi = Vec3::Constant(-INFINITY);
    for (std::size_t k = 0; k < centres.size(); ++k) {
        requirePositive(radii[k], "sphere union", "radius");
        rMin = std::min(rMin, radii[k]);
        lo = lo.cwiseMin(centres[k] - Vec3::Constant(radii[k]));
        hi = hi.cwiseMax(centres[k] + Vec3::Constant(radii[k]));
    }
    const double h = voxelSize > 0 ? voxelSize : rMin / 40.0;
    // Columns along z on an (x, y) grid: the union's z-extent in each column is exact (sorted interval
    // union), so the error comes only from the in-plane midpoint rule, O(h^2).
    const int nx = static_cast<int>(std::ceil((hi.x() - lo.x()) / h));
    const int ny = static_cast<int>(std::ceil((hi.y() - lo.y()) / h));
    RawMoments raw;
    std::vector<std::pair<double, double>> intervals;
    const double area = h * h;
    for (int ix = 0; ix < nx; ++ix) {
        const double x = lo.x() + (ix + 0.5) * h;
        for (int iy = 0; iy < ny; ++iy) {
            const double y = lo.y() + (iy + 0.5) * h;
            intervals.clear();
            for (std::size_t k = 0; k < centres.size(); ++k) {
                const double dx = x - centres[k].x(), dy = y - centres[k].y();
                const double rr = radii[k] * radii[k] - dx * dx - dy * dy;
                if (rr <= 0) continue;
                const double half = std::sqrt(rr);
                intervals.emplace_back(centres[k].z() - half, centres[k].z() + half);
            }
            if (intervals.empty()) continue;
            std::sort(intervals.begin(), intervals.end());
            double a = intervals[0].first, b = intervals[0].second;
            auto flush = [&](double za, double zb) {
                const double len = zb - za;
                const double mz = (zb * zb - za * za) / 2.0;
                const double mzz = (zb * zb * zb - za * za * za) / 3.0;
                raw.volume += area * len;
                raw.first += area * Vec3(x * len, y * len, mz);
                // The in-plane second moments of a square cell add h^2/12 to x^2 and y^2.
                raw.second(0, 0) += area * (x * x + h * h / 12.0) * len;
                raw.second(1, 1) += area * (y * y + h * h / 12.0) * len;
                raw.second(2, 2) += area * mzz;
                raw.second(0, 1) += area * x * y * len;
                raw.second(0, 2) += area * x * mz;
                raw.second(1, 2) += area * y * mz;
            };
            for (std::size_t k = 1; k < intervals.size(); ++k) {
                if (intervals[k].first <= b) {
                    b = std::max(b, intervals[k].second);
                } else {
                    flush(a, b);
                    a = intervals[k].first;
                    b = intervals[k].second;
                }
            }
            flush(a, b);
        }
    }
    raw.second(1, 0) = raw.second(0, 1);
    raw.second(2, 0) = raw.second(0, 2);
    raw.second(2, 1) = raw.second(1, 2);
    return fromRawMoments(raw, density);
}

MassProperties solidSphere(const Vec3& centre, double radius, double density) {
    MassProperties props;
    props.volume = 4.0 / 3.0 * std::numbers::pi * radius * radius * radius;
    props.mass = density * props.volume;
    props.centroid = centre;
    props.inertia = 0.4 * props.mass * radius * radius * Mat3::Identity();
    return props;
}

MassProperties solidBox(const Vec3& centre, const Vec3& size, double density) {
    MassProperties props;
    props.volume = size.prod();
    props.mass = density * props.volume;
    props.centroid = centre;
    const Vec3 s2 = size.cwiseProduct(size);
    props.inertia = Mat3::Zero();
    props.inertia(0, 0) = props.mass / 12.0 * (s2.y() + s2.z());
    props.inertia(1, 1) = props.mass / 12.0 * (s2.x() + s2.z());
    props.inertia(2, 2) = props.mass / 12.0 * (s2.x() + s2.y());
    return props;
}

} // namespace bdem::core
