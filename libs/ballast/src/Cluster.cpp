#include "bdem/ballast/Cluster.h"

#include "bdem/base/Error.h"
#include "bdem/base/Random.h"

#include <Eigen/Eigenvalues>

#include <algorithm>
#include <array>
#include <cmath>
#include <numbers>

namespace bdem::ballast {

double ClusterTemplate::volume() const {
    return static_cast<double>(centres.size()) * 4.0 / 3.0 * std::numbers::pi * radius * radius * radius;
}

double ClusterTemplate::boundingRadius() const {
    double r = 0;
    for (const Vec3& c : centres) r = std::max(r, c.norm() + radius);
    return r;
}

ClusterTemplate growCluster(int spheres, Random& rng) {
    if (spheres < 4) throw InputError("cluster", "spheres", std::to_string(spheres), "[4, inf): tetrahedral growth starts from four");
    ClusterTemplate c;
    c.radius = 1.0;
    // regular tetrahedron of edge 2 (unit spheres touching)
    const double a = 1.0 / std::sqrt(2.0);
    c.centres = {Vec3(1, 0, -a), Vec3(-1, 0, -a), Vec3(0, 1, a), Vec3(0, -1, a)};
    for (int i = 0; i < 4; ++i)
        for (int j = i + 1; j < 4; ++j) c.bonds.emplace_back(i, j);
    std::vector<std::array<int, 3>> faces = {{0, 1, 2}, {0, 1, 3}, {0, 2, 3}, {1, 2, 3}};
    const double apexHeight = std::sqrt(8.0 / 3.0); // of a regular tetrahedron of edge 2
    const double clearance = 2.0 - 1e-9;
    while (static_cast<int>(c.centres.size()) < spheres) {
        if (faces.empty()) throw Error("internal: tetrahedral growth ran out of free faces");
        const std::size_t pick = rng.index(faces.size());
        const auto [i, j, k] = faces[pick];
        const Vec3 centre = (c.centres[i] + c.centres[j] + c.centres[k]) / 3.0;
        const Vec3 normal = (c.centres[j] - c.centres[i]).cross(c.centres[k] - c.centres[i]).normalized();
        std::array<Vec3, 2> candidates = {centre + apexHeight * normal, centre - apexHeight * normal};
        std::array<bool, 2> free{};
        for (int side = 0; side < 2; ++side) {
            free[side] = true;
            for (const Vec3& member : c.centres)
                if ((member - candidates[side]).norm() < clearance) {
                    free[side] = false;
                    break;
                }
        }
        if (!free[0] && !free[1]) {
            faces.erase(faces.begin() + static_cast<std::ptrdiff_t>(pick));
            continue;
        }
        const int side = free[0] && free[1] ? static_cast<int>(rng.index(2)) : (free[0] ? 0 : 1);
        const int d = static_cast<int>(c.centres.size());
        c.centres.push_back(candidates[side]);
        c.bonds.emplace_back(i, d);
        c.bonds.emplace_back(j, d);
        c.bonds.emplace_back(k, d);
        faces.push_back({i, j, d});
        faces.push_back({j, k, d});
        faces.push_back({i, k, d});
    }
    Vec3 centroid = Vec3::Zero();
    for (const Vec3& x : c.centres) centroid += x;
    centroid /= static_cast<double>(c.centres.size());
    for (Vec3& x : c.centres) x -= centroid;
    c.sieveSize = sieveSizeOf(c.centres, c.radius);
    return c;
}

double sieveSizeOf(const std::vector<Vec3>& centres, double radius) {
    Vec3 mean = Vec3::Zero();
    for (const Vec3& x : centres) mean += x;
    mean /= static_cast<double>(centres.size());
    core::Mat3 covariance = core::Mat3::Zero();
    for (const Vec3& x : centres) covariance += (x - mean) * (x - mean).transpose();
    const Eigen::SelfAdjointEigenSolver<core::Mat3> solver(covariance);
    std::array<double, 3> extent{};
    for (int axis = 0; axis < 3; ++axis) {
        const Vec3 e = solver.eigenvectors().col(axis);
        double lo = INFINITY, hi = -INFINITY;
        for (const Vec3& x : centres) {
            lo = std::min(lo, x.dot(e));
            hi = std::max(hi, x.dot(e));
        }
        extent[axis] = hi - lo + 2 * radius;
    }
    std::sort(extent.begin(), extent.end());
    return extent[1];
}

void scaleToSieveSize(ClusterTemplate& cluster, double size) {
    const double factor = size / cluster.sieveSize;
    for (Vec3& x : cluster.centres) x *= factor;
    cluster.radius *= factor;
    cluster.sieveSize = size;
}

int spheresForSize(double size, double sizeMin, double sizeMax, int minSpheres, int maxSpheres) {
    const double t = sizeMax > sizeMin ? std::clamp((size - sizeMin) / (sizeMax - sizeMin), 0.0, 1.0) : 0.0;
    return static_cast<int>(std::lround(minSpheres + t * (maxSpheres - minSpheres)));
}

} // namespace bdem::ballast

#include "bdem/ballast/Gradation.h"
#include "bdem/core/Simulation.h"

namespace bdem::ballast {

std::vector<ClusterTemplate> generateClusters(const SieveCurve& curve, const ClusterRule& rule, double density,
                                              double totalMass, Random& rng) {
    const double sizeMin = rule.smallestSize * rule.sizeScale, sizeMax = curve.size.back() * rule.sizeScale;
    SieveCurve scaled = curve;
    for (double& d : scaled.size) d *= rule.sizeScale;
    return drawParticlesByMass(
        scaled, sizeMin, totalMass, rng,
        [&](double size) {
            ClusterTemplate c = growCluster(spheresForSize(size, sizeMin, sizeMax, rule.minSpheres, rule.maxSpheres), rng);
            scaleToSieveSize(c, size);
            return c;
        },
        [density](const ClusterTemplate& c) { return density * c.volume(); });
}

core::State templatesToState(const std::vector<ClusterTemplate>& templates, const MaterialSet& materials) {
    core::Simulation sim;
    core::Settings settings;
    settings.stiffnessConvention = materials.convention;
    sim.setSettings(settings);
    const int material = sim.addMaterial(materials.ballast);
    double spacing = 0;
    for (const ClusterTemplate& t : templates) spacing = std::max(spacing, 2.2 * t.boundingRadius());
    const int perRow = std::max(1, static_cast<int>(std::ceil(std::sqrt(static_cast<double>(templates.size())))));
    for (std::size_t p = 0; p < templates.size(); ++p) {
        const Vec3 site(spacing * static_cast<double>(p % perRow), spacing * static_cast<double>(p / perRow), 0.0);
        const int first = static_cast<int>(sim.sphereCount());
        for (const Vec3& x : templates[p].centres) sim.addSphere(site + x, templates[p].radius, material, Vec3::Zero(), static_cast<int>(p));
        for (const auto& [a, b] : templates[p].bonds) sim.addBond(first + a, first + b, materials.bond);
    }
    return sim.saveState();
}

std::vector<ClusterTemplate> templatesFromState(const core::State& state, const std::vector<double>& sieveSizes) {
    std::vector<ClusterTemplate> templates(sieveSizes.size());
    std::vector<int> first(sieveSizes.size(), -1);
    for (std::size_t k = 0; k < state.radius.size(); ++k) {
        const int g = state.group[k];
        if (g < 0 || static_cast<std::size_t>(g) >= templates.size())
            throw InputError("gradation stage: sphere " + std::to_string(k) + " belongs to no particle (group " +
                             std::to_string(g) + ")");
        if (first[g] < 0) first[g] = static_cast<int>(k);
        templates[g].centres.push_back(state.position[k]);
        templates[g].radius = state.radius[k];
    }
    for (const core::Bond& b : state.bonds) templates[state.group[b.i]].bonds.emplace_back(b.i - first[state.group[b.i]], b.j - first[state.group[b.i]]);
    for (std::size_t p = 0; p < templates.size(); ++p) {
        if (templates[p].centres.empty()) throw InputError("gradation stage: particle " + std::to_string(p) + " has no spheres");
        Vec3 centroid = Vec3::Zero();
        for (const Vec3& x : templates[p].centres) centroid += x;
        centroid /= static_cast<double>(templates[p].centres.size());
        for (Vec3& x : templates[p].centres) x -= centroid;
        templates[p].sieveSize = sieveSizes[p];
    }
    return templates;
}

} // namespace bdem::ballast
