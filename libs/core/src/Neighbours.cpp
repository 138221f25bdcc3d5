// Linked-cell neighbour search with a Verlet skin. The candidate list is a CSR by the lower sphere index
// with sorted columns, so contact history carries across rebuilds by merging two sorted rows, and each
// sphere's row is built by one thread: the result does not depend on the thread count.
#include "Geometry.h"
#include "bdem/core/Simulation.h"

#include <omp.h>

#include <algorithm>
#include <cmath>
#include <numeric>

namespace bdem::core {

namespace {
/// Contiguous block [begin, end) of n items for thread t of nt: fixed, so rows come out in order.
inline std::pair<std::size_t, std::size_t> blockOf(std::size_t n, int t, int nt) {
    return {n * static_cast<std::size_t>(t) / static_cast<std::size_t>(nt),
            n * static_cast<std::size_t>(t + 1) / static_cast<std::size_t>(nt)};
}
} // namespace

void Simulation::buildNeighbours() {
    const std::size_t n = radius_.size();
    ++builds_;
    const int threads = settings_.threads;

    // ---- cell grid -------------------------------------------------------------------------------------
    double rMax = 0;
    Vec3 lo = Vec3::Constant(INFINITY), hi = Vec3::Constant(-INFINITY);
    for (std::size_t s = 0; s < n; ++s) {
        rMax = std::max(rMax, radius_[s]);
        lo = lo.cwiseMin(pos_[s]);
        hi = hi.cwiseMax(pos_[s]);
    }
    double cell = 2.0 * rMax + skin_;
    if (n == 0) cell = 1.0;
    Eigen::Vector3i dims = Eigen::Vector3i::Ones();
    for (;;) {
        for (int k = 0; k < 3; ++k)
            dims[k] = n ? std::max(1, static_cast<int>(std::floor((hi[k] - lo[k]) / cell)) + 1) : 1;
        // A sparse scene (a few spheres far apart) must not allocate a huge empty grid.
        if (static_cast<double>(dims.x()) * dims.y() * dims.z() <= 8.0 * static_cast<double>(n) + 64.0) break;
        cell *= 1.5;
    }
    const std::size_t cells = static_cast<std::size_t>(dims.x()) * dims.y() * dims.z();
    std::vector<std::int32_t> cellOf(n), cellStart(cells + 1, 0), cellItems(n);
    auto cellCoord = [&](const Vec3& x) {
        Eigen::Vector3i c;
        for (int k = 0; k < 3; ++k) c[k] = std::clamp(static_cast<int>((x[k] - lo[k]) / cell), 0, dims[k] - 1);
        return c;
    };
    for (std::size_t s = 0; s < n; ++s) {
        const Eigen::Vector3i c = cellCoord(pos_[s]);
        cellOf[s] = static_cast<std::int32_t>((static_cast<std::size_t>(c.z()) * dims.y() + c.y()) * dims.x() + c.x());
        ++cellStart[cellOf[s] + 1];
    }
    std::partial_sum(cellStart.begin(), cellStart.end(), cellStart.begin());
    {
        std::vector<std::int32_t> fill(cellStart.begin(), cellStart.end() - 1);
        for (std::size_t s = 0; s < n; ++s) cellItems[fill[cellOf[s]]++] = static_cast<std::int32_t>(s);
    }

    // ---- candidate rows, merged with the old rows to carry history --------------------------------------
    std::vector<std::vector<std::int32_t>> threadJ(threads);
    std::vector<std::vector<PairHistory>> threadHist(threads);
    std::vector<std::int32_t> rowCount(n, 0);
    const std::vector<std::int32_t>& oldStart = pairStart_;
    const bool haveOld = oldStart.size() == n + 1;

#pragma omp parallel num_threads(threads)
    {
        const int t = omp_get_thread_num();
        const auto [begin, end] = blockOf(n, t, omp_get_num_threads());
        std::vector<std::int32_t>& outJ = threadJ[t];
        std::vector<PairHistory>& outHist = threadHist[t];
        outJ.clear();
        outHist.clear();
        std::vector<std::int32_t> row;
        for (std::size_t i = begin; i < end; ++i) {
            row.clear();
            const Vec3 xi = pos_[i];
            const double ri = radius_[i];
            const int ci = clumpOf_[i];
            const Eigen::Vector3i c = cellCoord(xi);
            for (int dz = -1; dz <= 1; ++dz) {
                const int z = c.z() + dz;
                if (z < 0 || z >= dims.z()) continue;
                for (int dy = -1; dy <= 1; ++dy) {
                    const int y = c.y() + dy;
                    if (y < 0 || y >= dims.y()) continue;
                    for (int dx = -1; dx <= 1; ++dx) {
                        const int x = c.x() + dx;
                        if (x < 0 || x >= dims.x()) continue;
                        const std::size_t id = (static_cast<std::size_t>(z) * dims.y() + y) * dims.x() + x;
                        for (int k = cellStart[id]; k < cellStart[id + 1]; ++k) {
                            const std::int32_t j = cellItems[k];
                            if (j <= static_cast<std::int32_t>(i)) continue;
                            if (ci >= 0 && clumpOf_[j] == ci) continue;
                            const double cut = ri + radius_[j] + skin_;
                            if ((pos_[j] - xi).squaredNorm() < cut * cut) row.push_back(j);
                        }
                    }
                }
            }
            // An intact bond keeps its pair in the list however far it has stretched.
            // (not inside one clump: a bond there is dormant until the clump is turned back into spheres)
            for (std::int32_t j : bondPartners_[i])
                if (ci < 0 || clumpOf_[j] != ci) row.push_back(j);
            std::sort(row.begin(), row.end());
            row.erase(std::unique(row.begin(), row.end()), row.end());
            rowCount[i] = static_cast<std::int32_t>(row.size());
            // merge with the old row: same j keeps its history
            int p = haveOld ? oldStart[i] : 0;
            const int pEnd = haveOld ? oldStart[i + 1] : 0;
            for (std::int32_t j : row) {
                while (p < pEnd && pairJ_[p] < j) ++p;
                outJ.push_back(j);
                outHist.push_back(p < pEnd && pairJ_[p] == j ? pairHist_[p] : PairHistory{});
            }
        }
    }

    std::vector<std::int32_t> newStart(n + 1, 0);
    for (std::size_t i = 0; i < n; ++i) newStart[i + 1] = newStart[i] + rowCount[i];
    const std::size_t pairs = static_cast<std::size_t>(newStart[n]);
    std::vector<std::int32_t> newJ(pairs);
    std::vector<PairHistory> newHist(pairs);
    {
        std::size_t offset = 0;
        for (int t = 0; t < threads; ++t) {
            std::copy(threadJ[t].begin(), threadJ[t].end(), newJ.begin() + static_cast<std::ptrdiff_t>(offset));
            std::copy(threadHist[t].begin(), threadHist[t].end(),
                      newHist.begin() + static_cast<std::ptrdiff_t>(offset));
            offset += threadJ[t].size();
        }
    }
    // Bond indices in the history are re-derived from the bond table, so a bond always finds its pair.
    for (std::size_t p = 0; p < pairs; ++p) newHist[p].bond = -1;
    for (std::size_t b = 0; b < bonds_.size(); ++b) {
        if (bonds_[b].state != BondState::Intact) continue;
        const auto first = newJ.begin() + newStart[bonds_[b].i], last = newJ.begin() + newStart[bonds_[b].i + 1];
        const auto it = std::lower_bound(first, last, bonds_[b].j);
        if (it == last || *it != bonds_[b].j) continue; // dormant inside a clump
        newHist[static_cast<std::size_t>(it - newJ.begin())].bond = static_cast<std::int32_t>(b);
    }
    pairStart_ = std::move(newStart);
    pairJ_ = std::move(newJ);
    pairHist_ = std::move(newHist);
    for (std::size_t i = 0; i < n; ++i)
        for (int p = pairStart_[i]; p < pairStart_[i + 1]; ++p) {
            const double a = sphereMass_[i], b = sphereMass_[pairJ_[p]];
            pairHist_[p].rootEffectiveMass = std::sqrt(a * b / (a + b));
        }
    // Forces of persisting contacts are recomputed before they are read, so zero is a safe start; the
    // touching flag carried with the history says which pairs will be written.
    pairForce_.assign(pairs, Vec3::Zero());
    pairTorqueJ_.assign(pairs, Vec3::Zero());

    // ---- reverse index: for each j, the pairs (i, j) in increasing i ------------------------------------
    revStart_.assign(n + 1, 0);
    for (std::size_t p = 0; p < pairs; ++p) ++revStart_[pairJ_[p] + 1];
    std::partial_sum(revStart_.begin(), revStart_.end(), revStart_.begin());
    revPair_.resize(pairs);
    {
        std::vector<std::int32_t> fill(revStart_.begin(), revStart_.end() - 1);
        for (std::size_t p = 0; p < pairs; ++p) revPair_[fill[pairJ_[p]]++] = static_cast<std::int32_t>(p);
    }

    buildWallCandidates();
    balanceWork();
    posAtBuild_ = pos_;
    for (Wall& wall : walls_) wall.displacementSinceBuild = Vec3::Zero();
}

void Simulation::balanceWork() {
    // Costs in rough units of one candidate pair; the split changes no result, only who computes what.
    const std::size_t n = radius_.size();
    const int threads = settings_.threads;
    auto split = [&](std::vector<std::size_t>& out, auto&& cost) {
        double total = 0;
        for (std::size_t s = 0; s < n; ++s) total += cost(s);
        out.assign(static_cast<std::size_t>(threads) + 1, n);
        out[0] = 0;
        double running = 0;
        int next = 1;
        for (std::size_t s = 0; s < n && next < threads; ++s) {
            running += cost(s);
            while (next < threads && running >= total * next / threads) out[next++] = s + 1;
        }
    };
    split(forceSplit_, [&](std::size_t s) {
        return 1.0 + (pairStart_[s + 1] - pairStart_[s]) + 1.5 * (wallStart_[s + 1] - wallStart_[s]);
    });
    split(gatherSplit_, [&](std::size_t s) { return 2.0 + 0.5 * (revStart_[s + 1] - revStart_[s]); });
}

std::pair<std::size_t, std::size_t> Simulation::rowsOf(const std::vector<std::size_t>& split, int t, int nt) const {
    if (static_cast<int>(split.size()) == nt + 1) return {split[t], split[t + 1]};
    return blockOf(radius_.size(), t, nt); // the runtime gave fewer threads than asked: plain blocks
}

void Simulation::buildWallCandidates() {
    const std::size_t n = radius_.size();
    std::vector<std::int32_t> newStart(n + 1, 0);
    std::vector<WallContact> found;
    // Axis-aligned bounds of each mesh wall, to skip whole meshes that are far away.
    std::vector<std::pair<Vec3, Vec3>> meshBounds(walls_.size());
    for (std::size_t w = 0; w < walls_.size(); ++w) {
        if (walls_[w].kind != WallKind::Mesh) continue;
        Vec3 lo = Vec3::Constant(INFINITY), hi = Vec3::Constant(-INFINITY);
        for (const auto& f : walls_[w].facets)
            for (const Vec3& v : f) {
                lo = lo.cwiseMin(v);
                hi = hi.cwiseMax(v);
            }
        meshBounds[w] = {lo, hi};
    }
    for (std::size_t s = 0; s < n; ++s) {
        const double reach = radius_[s] + skin_;
        const std::size_t rowBegin = found.size();
        for (std::size_t w = 0; w < walls_.size(); ++w) {
            const Wall& wall = walls_[w];
            if (wall.kind == WallKind::Plane) {
                if ((pos_[s] - wall.point).dot(wall.normal) < reach)
                    found.push_back(WallContact{static_cast<std::int32_t>(w), -1, Vec3::Zero(), Vec3::Zero()});
                continue;
            }
            const auto& [lo, hi] = meshBounds[w];
            if ((pos_[s].array() < lo.array() - reach).any() || (pos_[s].array() > hi.array() + reach).any())
                continue;
            for (std::size_t f = 0; f < wall.facets.size(); ++f) {
                const Vec3 q = detail::closestPointOnTriangle(pos_[s], wall.facets[f]);
                if ((q - pos_[s]).squaredNorm() < reach * reach)
                    found.push_back(WallContact{static_cast<std::int32_t>(w), static_cast<std::int32_t>(f),
                                                Vec3::Zero(), Vec3::Zero()});
            }
        }
        // carry the history of contacts that persist (rows are sorted by wall, then facet)
        if (wallStart_.size() == n + 1) {
            int p = wallStart_[s];
            for (std::size_t k = rowBegin; k < found.size(); ++k) {
                while (p < wallStart_[s + 1] &&
                       std::make_pair(wallContacts_[p].wall, wallContacts_[p].facet) <
                           std::make_pair(found[k].wall, found[k].facet))
                    ++p;
                if (p < wallStart_[s + 1] && wallContacts_[p].wall == found[k].wall &&
                    wallContacts_[p].facet == found[k].facet)
                    found[k].shear = wallContacts_[p].shear;
            }
        }
        newStart[s + 1] = static_cast<std::int32_t>(found.size());
    }
    wallStart_ = std::move(newStart);
    wallContacts_ = std::move(found);
}

} // namespace bdem::core
