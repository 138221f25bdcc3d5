// Linked-cell neighbour search with a Verlet skin. The candidate list is a CSR by the lower sphere index
// with sorted columns, so contact history carries across rebuilds by merging two sorted rows, and each
// sphere's row is built by one thread: the result does not depend on the thread count.
#include "Distribution.h"
#include "Geometry.h"
#include "bdem/base/Error.h"
#include "bdem/core/Simulation.h"

#include <omp.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <numeric>
#include <tuple>

namespace bdem::core {

namespace {
/// Contiguous block [begin, end) of n items for thread t of nt: fixed, so rows come out in order.
inline std::pair<std::size_t, std::size_t> blockOf(std::size_t n, int t, int nt) {
    return {n * static_cast<std::size_t>(t) / static_cast<std::size_t>(nt),
            n * static_cast<std::size_t>(t + 1) / static_cast<std::size_t>(nt)};
}
/// What a candidate pair carries across a rebuild (its bond and effective mass are derived again).
struct PairHistory {
    Vec3 shear = Vec3::Zero();
    std::int32_t touching = 0;
};
/// A sphere-wall candidate while the list is built, with the shear history it carries.
struct WallCandidate {
    std::int32_t wall = -1, facet = -1;
    Vec3 shear = Vec3::Zero();
};
} // namespace

void Simulation::buildNeighbours() {
    const std::size_t n = st_.radius.size();
    ++st_.neighbourBuilds;
    const int threads = st_.settings.threads;

    // ---- cell grid -------------------------------------------------------------------------------------
    // Along a periodic axis the grid spans one period and its cells wrap; a sphere is binned by its
    // wrapped coordinate. Elsewhere it spans the spheres' bounding box.
    const Settings& settings = st_.settings;
    const int axis = settings.periodicAxis;
    const double period = settings.periodicLength;
    // Bounds per thread block, combined after: a minimum or maximum is exact whatever the order, so the
    // grid does not depend on the thread count. (Serial, this and the binning below held a fifth of a
    // pour's rebuild at 2 threads.)
    std::vector<double> blockRMax(static_cast<std::size_t>(threads), 0.0);
    std::vector<Vec3> blockLo(static_cast<std::size_t>(threads), Vec3::Constant(INFINITY)),
        blockHi(static_cast<std::size_t>(threads), Vec3::Constant(-INFINITY));
#pragma omp parallel num_threads(threads)
    {
        const int t = omp_get_thread_num();
        const auto [begin, end] = blockOf(n, t, omp_get_num_threads());
        double r = 0;
        Vec3 low = Vec3::Constant(INFINITY), high = Vec3::Constant(-INFINITY);
        for (std::size_t s = begin; s < end; ++s) {
            r = std::max(r, st_.radius[s]);
            low = low.cwiseMin(st_.position[s]);
            high = high.cwiseMax(st_.position[s]);
        }
        blockRMax[t] = r;
        blockLo[t] = low;
        blockHi[t] = high;
    }
    double rMax = 0;
    Vec3 lo = Vec3::Constant(INFINITY), hi = Vec3::Constant(-INFINITY);
    for (int t = 0; t < threads; ++t) {
        rMax = std::max(rMax, blockRMax[t]);
        lo = lo.cwiseMin(blockLo[t]);
        hi = hi.cwiseMax(blockHi[t]);
    }
    if (axis >= 0) {
        const double reach = 2.0 * rMax + st_.skin;
        if (n > 0 && !(period >= 2.0 * reach))
            throw InputError("engine settings", "periodicLength", formatNumber(period),
                             "[" + formatNumber(2.0 * reach) + ", inf): at least twice the neighbour reach 2 r_max + skin, "
                             "so that a sphere meets one image of another at most");
        lo[axis] = settings.periodicOrigin;
        hi[axis] = settings.periodicOrigin + period;
    }
    double cell = 2.0 * rMax + st_.skin;
    if (n == 0) cell = 1.0;
    Eigen::Vector3i dims = Eigen::Vector3i::Ones();
    Vec3 cellSize = Vec3::Constant(cell);
    for (;;) {
        for (int k = 0; k < 3; ++k) {
            if (k == axis) {
                dims[k] = std::max(1, static_cast<int>(std::floor(period / cell)));
                cellSize[k] = period / dims[k];
            } else {
                dims[k] = n ? std::max(1, static_cast<int>(std::floor((hi[k] - lo[k]) / cell)) + 1) : 1;
                cellSize[k] = cell;
            }
        }
        // A sparse scene (a few spheres far apart) must not allocate a huge empty grid.
        if (static_cast<double>(dims.x()) * dims.y() * dims.z() <= 8.0 * static_cast<double>(n) + 64.0) break;
        cell *= 1.5;
    }
    const std::size_t cells = static_cast<std::size_t>(dims.x()) * dims.y() * dims.z();
    std::vector<std::int32_t> cellOf(n), cellStart(cells + 1, 0), cellItems(n);
    auto cellCoord = [&](const Vec3& x) {
        const Vec3 w = wrappedPosition(x);
        Eigen::Vector3i c;
        for (int k = 0; k < 3; ++k) c[k] = std::clamp(static_cast<int>((w[k] - lo[k]) / cellSize[k]), 0, dims[k] - 1);
        return c;
    };
#pragma omp parallel for schedule(static) num_threads(threads)
    for (std::size_t s = 0; s < n; ++s) {
        const Eigen::Vector3i c = cellCoord(st_.position[s]);
        cellOf[s] = static_cast<std::int32_t>((static_cast<std::size_t>(c.z()) * dims.y() + c.y()) * dims.x() + c.x());
    }
    for (std::size_t s = 0; s < n; ++s) ++cellStart[cellOf[s] + 1];
    std::partial_sum(cellStart.begin(), cellStart.end(), cellStart.begin());
    {
        std::vector<std::int32_t> fill(cellStart.begin(), cellStart.end() - 1);
        for (std::size_t s = 0; s < n; ++s) cellItems[fill[cellOf[s]]++] = static_cast<std::int32_t>(s);
    }
    // The cells next to cell c along axis k: a periodic axis wraps, and with fewer than three cells
    // each neighbour is visited once.
    auto neighbourCells = [&](int k, int c, std::array<int, 3>& out) {
        int count = 0;
        for (int d = -1; d <= 1; ++d) {
            int x = c + d;
            if (k == axis) {
                x = (x + dims[k]) % dims[k];
                if (std::find(out.begin(), out.begin() + count, x) != out.begin() + count) continue;
            } else if (x < 0 || x >= dims[k]) {
                continue;
            }
            out[count++] = x;
        }
        return count;
    };

    // the cells around (and including) the one of point x, in a fixed order
    auto forEachCellNear = [&](const Vec3& x, auto&& visitCell) {
        const Eigen::Vector3i c = cellCoord(x);
        std::array<int, 3> xs{}, ys{}, zs{};
        const int nx = neighbourCells(0, c.x(), xs), ny = neighbourCells(1, c.y(), ys), nz = neighbourCells(2, c.z(), zs);
        for (int a = 0; a < nz; ++a)
            for (int b = 0; b < ny; ++b)
                for (int e = 0; e < nx; ++e) visitCell((static_cast<std::size_t>(zs[a]) * dims.y() + ys[b]) * dims.x() + xs[e]);
    };
    // every sphere in those cells
    auto forEachNear = [&](const Vec3& x, auto&& visit) {
        forEachCellNear(x, [&](std::size_t id) {
            for (int k = cellStart[id]; k < cellStart[id + 1]; ++k) visit(cellItems[k]);
        });
    };

    const std::vector<std::int32_t>& oldStart = st_.pairStart;
    const bool haveOld = oldStart.size() == n + 1;
    // Rows that stand. While frozen_ stands no setter has run since the rebuild that classified it, so a
    // sphere held at rest now was held at rest then, and has not moved since. Where the cells around a
    // frozen sphere hold such spheres only, nothing within its reach has moved, so a search would find
    // the row it has, with the same history. Such a row is copied (1); where its pair forces were
    // evaluated since (or carried with it before), they are carried too (2), so that the pass after this
    // rebuild may skip it. A fill over a held bed rebuilds every few steps; searched whole, the held
    // bed's rows were most of each rebuild.
    std::vector<std::uint8_t> keptRow;
    if (haveOld && frozen_.size() == n && still_.size() == n) {
        std::vector<std::uint8_t> calmCell(cells, 1);
        for (std::size_t s = 0; s < n; ++s)
            if (!still_[s]) calmCell[static_cast<std::size_t>(cellOf[s])] = 0;
        keptRow.assign(n, 0);
        const std::uint8_t forcesStand = frozenPairsEvaluated_ ? 1 : 2;
#pragma omp parallel for schedule(static) num_threads(threads)
        for (std::size_t i = 0; i < n; ++i) {
            if (!frozen_[i] || !still_[i]) continue;
            bool calm = true;
            forEachCellNear(st_.position[i], [&](std::size_t id) { calm = calm && calmCell[id] != 0; });
            if (calm) keptRow[i] = frozen_[i] >= forcesStand ? 2 : 1;
        }
    }
    const std::size_t kept = static_cast<std::size_t>(std::count_if(keptRow.begin(), keptRow.end(), [](std::uint8_t k) { return k != 0; }));
    rowsKeptAtLastRebuild_ = kept;

    // ---- candidate rows, merged with the old rows to carry history --------------------------------------
    std::vector<std::vector<std::int32_t>> threadJ(threads);
    std::vector<std::vector<PairHistory>> threadHist(threads);
    std::vector<std::int32_t> rowCount(n, 0);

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
            if (kept && keptRow[i]) {
                for (int p = oldStart[i]; p < oldStart[i + 1]; ++p) {
                    outJ.push_back(st_.pairJ[p]);
                    outHist.push_back(PairHistory{st_.pairShear[p], st_.pairTouching[p]});
                }
                rowCount[i] = oldStart[i + 1] - oldStart[i];
                continue;
            }
            row.clear();
            const Vec3 xi = st_.position[i];
            const double ri = st_.radius[i];
            const int ci = st_.clump[i];
            forEachNear(xi, [&](std::int32_t j) {
                if (j <= static_cast<std::int32_t>(i)) return;
                if (ci >= 0 && st_.clump[j] == ci) return;
                const double cut = ri + st_.radius[j] + st_.skin;
                if (nearestImage(st_.position[j] - xi).squaredNorm() < cut * cut) row.push_back(j);
            });
            // An intact bond keeps its pair in the list however far it has stretched.
            // (not inside one clump: a bond there is dormant until the clump is turned back into spheres)
            for (std::int32_t j : bondPartners_[i])
                if (ci < 0 || st_.clump[j] != ci) row.push_back(j);
            std::sort(row.begin(), row.end());
            row.erase(std::unique(row.begin(), row.end()), row.end());
            rowCount[i] = static_cast<std::int32_t>(row.size());
            // merge with the old row: same j keeps its history
            int p = haveOld ? oldStart[i] : 0;
            const int pEnd = haveOld ? oldStart[i + 1] : 0;
            for (std::int32_t j : row) {
                while (p < pEnd && st_.pairJ[p] < j) ++p;
                outJ.push_back(j);
                outHist.push_back(p < pEnd && st_.pairJ[p] == j
                                      ? PairHistory{st_.pairShear[p], st_.pairTouching[p]}
                                      : PairHistory{});
            }
        }
    }

    std::vector<std::int32_t> newStart(n + 1, 0);
    for (std::size_t i = 0; i < n; ++i) newStart[i + 1] = newStart[i] + rowCount[i];
    const std::size_t pairs = static_cast<std::size_t>(newStart[n]);
    std::vector<std::int32_t> newJ(pairs);
    // the old history was read by the merge above; its columns now take the new rows in place
    st_.pairShear.resize(pairs);
    st_.pairTouching.resize(pairs);
    {
        std::size_t offset = 0;
        for (int t = 0; t < threads; ++t) {
            std::copy(threadJ[t].begin(), threadJ[t].end(), newJ.begin() + static_cast<std::ptrdiff_t>(offset));
            for (std::size_t k = 0; k < threadHist[t].size(); ++k) {
                st_.pairShear[offset + k] = threadHist[t][k].shear;
                st_.pairTouching[offset + k] = threadHist[t][k].touching;
            }
            offset += threadJ[t].size();
            std::vector<PairHistory>().swap(threadHist[t]);
        }
    }
    // Bond indices in the history are re-derived from the bond table, so a bond always finds its pair.
    st_.pairBond.assign(pairs, -1);
    for (std::size_t b = 0; b < st_.bonds.size(); ++b) {
        if (st_.bonds[b].state != BondState::Intact) continue;
        const auto first = newJ.begin() + newStart[st_.bonds[b].i], last = newJ.begin() + newStart[st_.bonds[b].i + 1];
        const auto it = std::lower_bound(first, last, st_.bonds[b].j);
        if (it == last || *it != st_.bonds[b].j) continue; // dormant inside a clump
        st_.pairBond[static_cast<std::size_t>(it - newJ.begin())] = static_cast<std::int32_t>(b);
    }
    // the rows whose forces are carried read them at their old places
    const bool carry = std::find(keptRow.begin(), keptRow.end(), std::uint8_t{2}) != keptRow.end();
    std::vector<std::int32_t> carriedStart;
    std::vector<Vec3> carriedForce, carriedTorqueJ;
    if (carry) {
        carriedStart = std::move(st_.pairStart);
        carriedForce = std::move(st_.pairForce);
        carriedTorqueJ = std::move(st_.pairTorqueJ);
    }
    st_.pairStart = std::move(newStart);
    st_.pairJ = std::move(newJ);
    st_.pairRootEffectiveMass.resize(pairs);
    // Forces of persisting contacts are recomputed before they are read, so zero is a safe start; the
    // touching flag carried with the history says which pairs will be written. (Eigen's resize leaves
    // the new entries unset, so each is written once, by the thread of its row.)
    st_.pairForce.resize(pairs);
    st_.pairTorqueJ.resize(pairs);
#pragma omp parallel for schedule(static) num_threads(threads)
    for (std::size_t i = 0; i < n; ++i) {
        const bool carried = carry && keptRow[i] == 2;
        for (int p = st_.pairStart[i]; p < st_.pairStart[i + 1]; ++p) {
            const double a = st_.mass[i], b = st_.mass[st_.pairJ[p]];
            st_.pairRootEffectiveMass[p] = std::sqrt(a * b / (a + b));
            if (carried) {
                const std::size_t from = static_cast<std::size_t>(carriedStart[i] + (p - st_.pairStart[i]));
                st_.pairForce[p] = carriedForce[from];
                st_.pairTorqueJ[p] = carriedTorqueJ[from];
            } else {
                st_.pairForce[p].setZero();
                st_.pairTorqueJ[p].setZero();
            }
        }
    }
    std::vector<Vec3>().swap(carriedForce);
    std::vector<Vec3>().swap(carriedTorqueJ);

    buildReverseIndex();

    // a sphere near a mirror plane looks for partners around its own image through the plane(s)
    buildMirrorPairs(forEachNear, rMax);
    computePeriodicShifts(st_.position);
    buildWallCandidates();
    classifyFrozenSpheres();
    // a sphere frozen again whose row and forces were carried stands as it was: its sum too, which the
    // last pass that evaluated it made of the same pairs
    if (carry && !frozen_.empty())
        for (std::size_t i = 0; i < n; ++i)
            if (frozen_[i] && keptRow[i] == 2) frozen_[i] = 2;
    balanceWork();
    st_.positionAtBuild = st_.position;
    for (Wall& wall : st_.walls) wall.displacementSinceBuild = Vec3::Zero();
}

template <class CellsNear>
void Simulation::buildMirrorPairs(CellsNear&& cellsNear, double rMax) {
    const Settings& settings = st_.settings;
    std::vector<std::int32_t> oldI = std::move(st_.mirrorI), oldJ = std::move(st_.mirrorJ),
                              oldTouching = std::move(st_.mirrorTouching);
    std::vector<std::uint8_t> oldImage = std::move(st_.mirrorImage);
    std::vector<Vec3> oldShear = std::move(st_.mirrorShear);
    for (auto* column : {&st_.mirrorI, &st_.mirrorJ, &st_.mirrorTouching}) column->clear();
    st_.mirrorImage.clear();
    st_.mirrorShear.clear();
    st_.mirrorForce.clear();
    if (!settings.mirrored()) return;
    const std::size_t n = st_.radius.size();
    const double reach = 2.0 * rMax + st_.skin;
    for (int axis = 0; axis < 3; ++axis)
        if ((settings.mirrorPlanes & (1 << axis)) && (settings.mirrorPlanes & (1 << (axis + 3))) &&
            n > 0 && !(settings.mirrorUpper[axis] - settings.mirrorLower[axis] >= 2.0 * reach))
            throw InputError("engine settings", std::string("mirrorUpper.") + "xyz"[axis],
                             formatNumber(settings.mirrorUpper[axis]),
                             "[" + formatNumber(settings.mirrorLower[axis] + 2.0 * reach) +
                                 ", inf): the two mirror planes on one axis at least twice the neighbour reach "
                                 "2 r_max + skin apart, so that a sphere meets the image through one of them at most");
    std::size_t old = 0;
    std::vector<std::pair<std::int32_t, std::uint8_t>> row;
    for (std::size_t i = 0; i < n; ++i) {
        const Vec3 xi = st_.position[i];
        const double ri = st_.radius[i];
        unsigned near = 0;
        for (int bit = 0; bit < 6; ++bit)
            if ((settings.mirrorPlanes & (1 << bit)) && std::abs(xi[bit % 3] - settings.mirrorPlane(bit)) < ri + rMax + st_.skin)
                near |= 1u << bit;
        if (near == 0) continue;
        row.clear();
        // every image through a set of the near planes, one plane per axis (corners see two or three)
        for (unsigned mask = 1; mask < 64; ++mask) {
            if ((mask & ~near) || (mask & (mask >> 3) & 7u)) continue;
            const MirrorImage image(settings, mask);
            cellsNear(image.point(xi), [&](std::int32_t j) {
                if (j < static_cast<std::int32_t>(i)) return;
                const int c = st_.clump[j];
                // the image of a cut clump through its own planes is the clump's other part: no contact
                if (c >= 0 && c == st_.clump[i] && (mask & ~static_cast<unsigned>(st_.clumpMirrorCut[c])) == 0) return;
                const double cut = ri + st_.radius[j] + st_.skin;
                if (nearestImage(image.point(st_.position[j]) - xi).squaredNorm() < cut * cut)
                    row.emplace_back(j, static_cast<std::uint8_t>(mask));
            });
        }
        std::sort(row.begin(), row.end());
        row.erase(std::unique(row.begin(), row.end()), row.end());
        const auto key = [](std::int32_t a, std::int32_t b, std::uint8_t m) { return std::make_tuple(a, b, m); };
        for (const auto& [j, mask] : row) {
            const auto wanted = key(static_cast<std::int32_t>(i), j, mask);
            while (old < oldI.size() && key(oldI[old], oldJ[old], oldImage[old]) < wanted) ++old;
            const bool kept = old < oldI.size() && key(oldI[old], oldJ[old], oldImage[old]) == wanted;
            st_.mirrorI.push_back(static_cast<std::int32_t>(i));
            st_.mirrorJ.push_back(j);
            st_.mirrorImage.push_back(mask);
            st_.mirrorShear.push_back(kept ? oldShear[old] : Vec3::Zero());
            st_.mirrorTouching.push_back(kept ? oldTouching[old] : 0);
        }
    }
    st_.mirrorForce.assign(st_.mirrorI.size(), Vec3::Zero());
}

void Simulation::computePeriodicShifts(const std::vector<Vec3>& atBuild) {
    pairShift_.clear();
    sphereShift_.clear();
    const Settings& settings = st_.settings;
    if (!settings.periodic()) return;
    const int axis = settings.periodicAxis;
    const double period = settings.periodicLength;
    // fixed from one rebuild to the next: no body moves half a period in that time
    const std::size_t n = st_.radius.size();
    sphereShift_.resize(n);
    for (std::size_t s = 0; s < n; ++s)
        sphereShift_[s] = period * std::floor((atBuild[s][axis] - settings.periodicOrigin) / period);
    pairShift_.resize(st_.pairJ.size());
    for (std::size_t i = 0; i < n; ++i)
        for (int p = st_.pairStart[i]; p < st_.pairStart[i + 1]; ++p)
            pairShift_[p] = period * std::nearbyint((atBuild[st_.pairJ[p]][axis] - atBuild[i][axis]) / period);
}

void Simulation::balanceWork() {
    // Costs in rough units of one candidate pair; the split changes no result, only who computes what.
    std::size_t first = 0, n = st_.radius.size();
    if (dist_) {
        // the threads share this process's block
        distributeWork();
        first = dist_->begin();
        n = dist_->end();
    }
    const int threads = st_.settings.threads;
    auto split = [&](std::vector<std::size_t>& out, auto&& cost) {
        double total = 0;
        for (std::size_t s = first; s < n; ++s) total += cost(s);
        out.assign(static_cast<std::size_t>(threads) + 1, n);
        out[0] = first;
        double running = 0;
        int next = 1;
        for (std::size_t s = first; s < n && next < threads; ++s) {
            running += cost(s);
            while (next < threads && running >= total * next / threads) out[next++] = s + 1;
        }
    };
    // a frozen sphere costs a look at its flag: weighed as its pairs, its rows would leave one thread
    // with the moving part of a held bed and the other idle
    const auto frozen = [&](std::size_t s) { return !frozen_.empty() && frozen_[s]; };
    split(forceSplit_, [&](std::size_t s) {
        if (frozen(s)) return 0.05;
        return 1.0 + (st_.pairStart[s + 1] - st_.pairStart[s]) + 1.5 * (st_.wallStart[s + 1] - st_.wallStart[s]);
    });
    split(gatherSplit_, [&](std::size_t s) { return frozen(s) ? 0.05 : 1.0; });
    collectHalos(first, n);
}

void Simulation::collectHalos(std::size_t first, std::size_t end) {
    // every process holds the whole pair table, so a block's halo may start in another process's rows
    const std::size_t blocks = forceSplit_.size() - 1;
    std::vector<std::vector<std::int32_t>> halo(blocks);
    for (std::size_t i = 0; i < end; ++i)
        for (int p = st_.pairStart[i]; p < st_.pairStart[i + 1]; ++p) {
            const auto j = static_cast<std::size_t>(st_.pairJ[p]);
            if (j < first || j >= end) continue;
            const auto block = static_cast<std::size_t>(std::upper_bound(forceSplit_.begin() + 1, forceSplit_.end() - 1, j) -
                                                        (forceSplit_.begin() + 1));
            if (i < forceSplit_[block]) halo[block].push_back(p);
        }
    haloStart_.assign(blocks + 1, 0);
    haloPair_.clear();
    for (std::size_t b = 0; b < blocks; ++b) {
        haloPair_.insert(haloPair_.end(), halo[b].begin(), halo[b].end());
        haloStart_[b + 1] = static_cast<std::int32_t>(haloPair_.size());
    }
}

void Simulation::classifyFrozenSpheres() {
    forgetFrozenSpheres();
    // under -parallel each process steps its own block with ghosts; the skip is not worth a protocol there
    if (!heldAtRestSkipped_ || dist_) return;
    // a rebuild inside step() follows its findStillSpheres, the first one (ensureReady) comes before it
    findStillSpheres();
    if (still_.empty()) return;
    const std::size_t n = st_.radius.size();
    std::vector<std::uint8_t> still = still_;
    // a sphere with a mirror image near it meets that image's moving partners
    for (std::size_t k = 0; k < st_.mirrorI.size(); ++k) still[st_.mirrorI[k]] = still[st_.mirrorJ[k]] = 0;
    // frozen: still, no wall near it, every partner of its row still, and in no moving sphere's row
    std::vector<std::uint8_t> frozen(n, 0);
    for (std::size_t i = 0; i < n; ++i) {
        bool calm = still[i] && st_.wallStart[i] == st_.wallStart[i + 1];
        for (int p = st_.pairStart[i]; calm && p < st_.pairStart[i + 1]; ++p) calm = still[st_.pairJ[p]];
        frozen[i] = calm ? 1 : 0;
    }
    for (std::size_t i = 0; i < n; ++i)
        if (!still[i])
            for (int p = st_.pairStart[i]; p < st_.pairStart[i + 1]; ++p) frozen[st_.pairJ[p]] = 0;
    if (std::find(frozen.begin(), frozen.end(), std::uint8_t{1}) != frozen.end()) frozen_ = std::move(frozen);
}

void Simulation::findStillSpheres() {
    still_.clear();
    const std::size_t n = st_.radius.size();
    std::size_t first = 0;
    while (first < n && !heldAtRest(st_, first)) ++first;
    if (first == n) return; // the usual scene: one pass over the spheres, nothing kept
    still_.assign(n, 0);
    for (std::size_t s = first; s < n; ++s) still_[s] = heldAtRest(st_, s);
}

std::size_t Simulation::frozenSphereCount() const {
    return static_cast<std::size_t>(frozen_.size() - std::count(frozen_.begin(), frozen_.end(), std::uint8_t{0}));
}

std::pair<std::size_t, std::size_t> Simulation::rowsOf(const std::vector<std::size_t>& split, int t, int nt) const {
    if (static_cast<int>(split.size()) == nt + 1) return {split[t], split[t + 1]};
    // the runtime gave fewer threads than asked: plain blocks of the same rows
    const auto [begin, end] = blockOf(split.back() - split.front(), t, nt);
    return {split.front() + begin, split.front() + end};
}

void Simulation::buildWallCandidates() {
    const std::size_t n = st_.radius.size();
    std::vector<std::int32_t> newStart(n + 1, 0);
    // Axis-aligned bounds of each mesh wall, to skip whole meshes that are far away.
    std::vector<std::pair<Vec3, Vec3>> meshBounds(st_.walls.size());
    for (std::size_t w = 0; w < st_.walls.size(); ++w) {
        if (st_.walls[w].kind != WallKind::Mesh) continue;
        Vec3 lo = Vec3::Constant(INFINITY), hi = Vec3::Constant(-INFINITY);
        for (const auto& f : st_.walls[w].facets)
            for (const Vec3& v : f) {
                lo = lo.cwiseMin(v);
                hi = hi.cwiseMax(v);
            }
        meshBounds[w] = {lo, hi};
    }
    // Each thread finds the rows of its block of spheres, then the blocks are joined in order: the list
    // is the same for any thread count.
    const int threads = st_.settings.threads;
    std::vector<std::vector<WallCandidate>> blockFound(static_cast<std::size_t>(threads));
    const bool haveOld = st_.wallStart.size() == n + 1;
#pragma omp parallel num_threads(threads)
    {
        const int t = omp_get_thread_num();
        const auto [begin, end] = blockOf(n, t, omp_get_num_threads());
        std::vector<WallCandidate>& found = blockFound[static_cast<std::size_t>(t)];
        found.clear();
        for (std::size_t s = begin; s < end; ++s) {
            const double reach = st_.radius[s] + st_.skin;
            const std::size_t rowBegin = found.size();
            const Vec3 x = wallSidePosition(s, st_.position[s]);
            for (std::size_t w = 0; w < st_.walls.size(); ++w) {
                const Wall& wall = st_.walls[w];
                if (wall.kind == WallKind::Plane) {
                    if ((x - wall.point).dot(wall.normal) < reach)
                        found.push_back(WallCandidate{static_cast<std::int32_t>(w), -1, Vec3::Zero()});
                    continue;
                }
                const auto& [lo, hi] = meshBounds[w];
                if ((x.array() < lo.array() - reach).any() || (x.array() > hi.array() + reach).any())
                    continue;
                for (std::size_t f = 0; f < wall.facets.size(); ++f) {
                    const Vec3 q = detail::closestPointOnTriangle(x, wall.facets[f]);
                    if ((q - x).squaredNorm() < reach * reach)
                        found.push_back(
                            WallCandidate{static_cast<std::int32_t>(w), static_cast<std::int32_t>(f), Vec3::Zero()});
                }
            }
            // carry the history of contacts that persist (rows are sorted by wall, then facet)
            if (haveOld) {
                int p = st_.wallStart[s];
                for (std::size_t k = rowBegin; k < found.size(); ++k) {
                    while (p < st_.wallStart[s + 1] &&
                           std::make_pair(st_.wallContactWall[p], st_.wallContactFacet[p]) <
                               std::make_pair(found[k].wall, found[k].facet))
                        ++p;
                    if (p < st_.wallStart[s + 1] && st_.wallContactWall[p] == found[k].wall &&
                        st_.wallContactFacet[p] == found[k].facet)
                        found[k].shear = st_.wallContactShear[p];
                }
            }
            newStart[s + 1] = static_cast<std::int32_t>(found.size() - rowBegin); // the row's length for now
        }
    }
    for (std::size_t s = 0; s < n; ++s) newStart[s + 1] += newStart[s];
    st_.wallStart = std::move(newStart);
    const std::size_t contacts = static_cast<std::size_t>(st_.wallStart[n]);
    st_.wallContactWall.resize(contacts);
    st_.wallContactFacet.resize(contacts);
    st_.wallContactShear.resize(contacts);
    st_.wallContactForce.assign(contacts, Vec3::Zero());
    std::size_t k = 0;
    for (const auto& found : blockFound)
        for (const WallCandidate& c : found) {
            st_.wallContactWall[k] = c.wall;
            st_.wallContactFacet[k] = c.facet;
            st_.wallContactShear[k] = c.shear;
            ++k;
        }
}

int Simulation::meshRowShadow(std::size_t s, int k, const Vec3& x) const {
    const std::int32_t w = st_.wallContactWall[k];
    const Wall& wall = st_.walls[w];
    if (wall.kind != WallKind::Mesh) return -1;
    // A face contact is always the sphere's own: on a flat or concave stretch of mesh the sphere touches
    // each face it is over. An edge or vertex contact is real only where no face of the mesh is touched
    // (a convex ridge or corner), and there every facet meeting at it gives the same point: one counts.
    const detail::WallGeometry mine = detail::wallContactGeometry(wall, st_.wallContactFacet[k], x);
    if (mine.onFace) return -1;
    const double r = st_.radius[s];
    int shadow = -1;
    double nearest = mine.distance;
    for (int o = st_.wallStart[s]; o < st_.wallStart[s + 1]; ++o) {
        if (o == k || st_.wallContactWall[o] != w) continue;
        const detail::WallGeometry other = detail::wallContactGeometry(wall, st_.wallContactFacet[o], x);
        if (!(other.distance < r)) continue;
        if (other.onFace) return o;
        if (other.distance < nearest || (other.distance == nearest && o < k && shadow < 0)) {
            nearest = other.distance;
            shadow = o;
        }
    }
    return shadow;
}

} // namespace bdem::core
