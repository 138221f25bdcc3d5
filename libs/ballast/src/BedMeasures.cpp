#include "bdem/ballast/BedMeasures.h"

#include "bdem/base/Random.h"

#include <algorithm>
#include <cmath>
#include <map>
#include <numbers>
#include <set>
#include <tuple>
#include <unordered_map>

namespace bdem::ballast {

using core::Vec3;

BedMeasures measureBed(const core::State& s, const geometry::Polygon& section, double modelStart, double modelEnd,
                       const std::vector<double>& sieveSizeOfGroup, std::uint64_t seed) {
    BedMeasures m;
    const std::size_t n = s.radius.size();
    m.spheres = n;
    // clusters and their centroids
    std::map<int, std::pair<Vec3, int>> centroid;
    std::map<int, double> volumeOf;
    for (std::size_t k = 0; k < n; ++k) {
        const double v = 4.0 / 3.0 * std::numbers::pi * std::pow(s.radius[k], 3);
        m.solidVolume += v;
        auto& [sum, count] = centroid[s.group[k]];
        if (count == 0) sum = Vec3::Zero();
        sum += s.position[k];
        ++count;
        volumeOf[s.group[k]] += v;
    }
    m.clusters = centroid.size();
    double inside = 0, massSum = 0, sizeSum = 0;
    for (const auto& [group, entry] : centroid) {
        const Vec3 c = entry.first / entry.second;
        if (section.contains(geometry::Vec2(c.x(), c.z()))) inside += volumeOf[group];
        if (group >= 0 && static_cast<std::size_t>(group) < sieveSizeOfGroup.size()) {
            massSum += volumeOf[group];
            sizeSum += volumeOf[group] * sieveSizeOfGroup[group];
        }
    }
    m.meanSieveSize = massSum > 0 ? sizeSum / massSum : 0.0;
    // a model mirrored at the centreline holds the half x >= 0 of the section
    const bool halfWidth = s.settings.mirrorPlanes & 1;
    const double modelLength = modelEnd - modelStart;
    m.sectionPorosity = 1.0 - inside / ((halfWidth ? 0.5 : 1.0) * section.area() * modelLength);

    // coordination from touching pairs of different clusters
    std::set<std::pair<int, int>> particlePairs;
    std::size_t sphereContacts = 0;
    if (s.prepared)
        for (std::size_t i = 0; i < n; ++i)
            for (int p = s.pairStart[i]; p < s.pairStart[i + 1]; ++p) {
                const int j = s.pairJ[p];
                if (!s.pairTouching[p] || s.group[i] == s.group[j]) continue;
                ++sphereContacts;
                particlePairs.insert(std::minmax(s.group[i], s.group[j]));
            }
    double particleEnds = 2.0 * static_cast<double>(particlePairs.size());
    double sphereEnds = 2.0 * static_cast<double>(sphereContacts);
    // A mirrored model's particles also touch the images of particles (their own included): a contact
    // with another particle's image is one for each of the two (the full scene has its mirror), one with
    // the own image is one for the particle.
    std::set<std::tuple<int, int, int>> imagePairs;
    for (std::size_t k = 0; k < s.mirrorI.size(); ++k) {
        if (!s.mirrorTouching[k]) continue;
        const int a = s.group[s.mirrorI[k]], b = s.group[s.mirrorJ[k]];
        imagePairs.insert({std::min(a, b), std::max(a, b), s.mirrorImage[k]});
        sphereEnds += s.mirrorI[k] == s.mirrorJ[k] ? 1.0 : 2.0;
    }
    for (const auto& [a, b, image] : imagePairs) particleEnds += a == b ? 1.0 : 2.0;
    m.coordination = m.clusters ? particleEnds / static_cast<double>(m.clusters) : 0.0;
    m.sphereCoordination = n ? sphereEnds / static_cast<double>(n) : 0.0;

    // porosity sampled in the core: points at least one mean size from the section's boundary and the ends
    const double margin = std::max(m.meanSieveSize, 1e-9);
    if (modelLength > 2 * margin && n > 0) {
        double rMax = 0;
        for (double r : s.radius) rMax = std::max(rMax, r);
        const double cell = 2 * rMax;
        std::unordered_map<std::uint64_t, std::vector<std::uint32_t>> grid;
        auto key = [cell](const Vec3& x, int dx, int dy, int dz) {
            const auto c = [cell](double v, int d) { return static_cast<std::uint64_t>(std::floor(v / cell) + d + (1 << 20)); };
            return (c(x.x(), dx) << 42) ^ (c(x.y(), dy) << 21) ^ c(x.z(), dz);
        };
        // with periodic ends a sphere may have crossed one: its wrapped place is where it fills the bed
        std::vector<Vec3> at(n);
        for (std::size_t k = 0; k < n; ++k) at[k] = s.settings.wrapped(s.position[k]);
        for (std::size_t k = 0; k < n; ++k) grid[key(at[k], 0, 0, 0)].push_back(static_cast<std::uint32_t>(k));
        double xMin = INFINITY, xMax = -INFINITY, zMin = INFINITY, zMax = -INFINITY;
        for (const auto& v : section.vertices()) {
            xMin = std::min(xMin, v.x());
            xMax = std::max(xMax, v.x());
            zMin = std::min(zMin, v.y());
            zMax = std::max(zMax, v.y());
        }
        Random rng(seed);
        std::size_t hits = 0;
        const std::size_t wanted = 200000;
        for (std::size_t tries = 0; m.coreSamples < wanted && tries < 50 * wanted; ++tries) {
            Vec3 x(rng.uniform(xMin, xMax), rng.uniform(modelStart + margin, modelEnd - margin), rng.uniform(zMin, zMax));
            const geometry::Vec2 p(x.x(), x.z());
            if (!section.contains(p) || section.distanceToBoundary(p) < margin) continue;
            if (halfWidth) x.x() = std::abs(x.x()); // the half x < 0 is the mirror image of the model
            ++m.coreSamples;
            bool solid = false;
            for (int dz = -1; dz <= 1 && !solid; ++dz)
                for (int dy = -1; dy <= 1 && !solid; ++dy)
                    for (int dx = -1; dx <= 1 && !solid; ++dx) {
                        const auto it = grid.find(key(x, dx, dy, dz));
                        if (it == grid.end()) continue;
                        for (std::uint32_t k : it->second)
                            if ((at[k] - x).squaredNorm() < s.radius[k] * s.radius[k]) {
                                solid = true;
                                break;
                            }
                    }
            hits += solid;
        }
        if (m.coreSamples > 1000) m.corePorosity = 1.0 - static_cast<double>(hits) / static_cast<double>(m.coreSamples);
    }
    return m;
}

std::vector<ProfilePoint> surfaceProfile(const core::State& s, const geometry::Polygon& section, double binWidth) {
    double xMin = INFINITY, xMax = -INFINITY;
    for (const auto& v : section.vertices()) {
        xMin = std::min(xMin, v.x());
        xMax = std::max(xMax, v.x());
    }
    const int bins = std::max(1, static_cast<int>(std::floor((xMax - xMin) / binWidth)));
    const double width = (xMax - xMin) / bins;
    std::vector<ProfilePoint> profile(static_cast<std::size_t>(bins));
    for (int b = 0; b < bins; ++b) {
        profile[b].x = xMin + (b + 0.5) * width;
        profile[b].target = section.verticalExtent(profile[b].x).second;
    }
    for (std::size_t k = 0; k < s.radius.size(); ++k)
        for (double side : {1.0, -1.0}) {
            // a model mirrored at the centreline stands for its mirror image at x < 0 too
            if (side < 0 && !(s.settings.mirrorPlanes & 1)) break;
            const int b = static_cast<int>(std::floor((side * s.position[k].x() - xMin) / width));
            if (b < 0 || b >= bins) continue;
            const double top = s.position[k].z() + s.radius[k];
            if (std::isnan(profile[b].surface) || top > profile[b].surface) profile[b].surface = top;
        }
    return profile;
}

} // namespace bdem::ballast
