// Renumbering a saved state so that bodies close in space are close in memory. The step reads each
// candidate partner's motion by its index; in placement order (random within each band of a rain) those
// reads miss the caches, and the settled 100k benchmark bed ran 1.46 to 1.50 times slower shuffled than in a
// space-filling order (doc/engine.md, "Spheres in space order").
#include "bdem/core/State.h"

#include <algorithm>
#include <cstdint>
#include <numeric>
#include <stdexcept>

namespace bdem::core {

namespace {

/// Puts the rows of every column of one structure-of-arrays table in the order `order` (row k of the
/// result is row order[k]); empty optional columns stay empty.
struct RowPermutation {
    Table table;
    const std::vector<std::int32_t>& order;
    template <class T>
    void operator()(Column<T> column) const {
        if (column.info.table != table || column.values.size() != order.size()) return;
        std::vector<T> permuted;
        permuted.reserve(order.size());
        for (const std::int32_t from : order) permuted.push_back(column.values[static_cast<std::size_t>(from)]);
        column.values.swap(permuted);
    }
    template <class Row, class T>
    void operator()(const Field<Row, T>&) const {}
    template <class T>
    void operator()(const Value<T>&) const {}
};

/// 21 bits of each coordinate interleaved: the Z-order curve.
std::uint64_t mortonKey(std::uint32_t x, std::uint32_t y, std::uint32_t z) {
    const auto spread = [](std::uint64_t v) {
        v &= 0x1fffff;
        v = (v | v << 32) & 0x1f00000000ffffull;
        v = (v | v << 16) & 0x1f0000ff0000ffull;
        v = (v | v << 8) & 0x100f00f00f00f00full;
        v = (v | v << 4) & 0x10c30c30c30c30c3ull;
        v = (v | v << 2) & 0x1249249249249249ull;
        return v;
    };
    return spread(x) | spread(y) << 1 | spread(z) << 2;
}

/// A run of spheres that moves together in the renumbering: a clump's members, a bonded cluster's
/// members (consecutive free spheres of one group), or one free sphere.
struct Unit {
    std::int32_t first, end;
    Vec3 centre;
    std::uint64_t key = 0;
};

} // namespace

std::vector<std::int32_t> spatialOrder(State& s) {
    if (s.prepared)
        throw std::logic_error("spatialOrder: the state holds neighbour tables; renumber only a state without them");
    // an unprepared state may still hold the tables of its last run, under the old numbers
    dropNeighbourTables(s);
    const auto n = static_cast<std::int32_t>(s.radius.size());
    std::vector<Unit> units;
    for (std::int32_t k = 0; k < n;) {
        std::int32_t end = k + 1;
        if (s.clump[k] >= 0) end = s.clumpEnd[static_cast<std::size_t>(s.clump[k])];
        else if (s.group[k] >= 0)
            while (end < n && s.clump[end] < 0 && s.group[end] == s.group[k]) ++end;
        Vec3 centre = Vec3::Zero();
        for (std::int32_t m = k; m < end; ++m) centre += s.position[m];
        units.push_back(Unit{k, end, s.settings.wrapped(centre / (end - k))});
        k = end;
    }
    Vec3 lo = Vec3::Constant(INFINITY), hi = Vec3::Constant(-INFINITY);
    for (const Unit& u : units) lo = lo.cwiseMin(u.centre), hi = hi.cwiseMax(u.centre);
    const double span = std::max((hi - lo).maxCoeff(), 1e-300);
    const double scale = static_cast<double>((1u << 21) - 1) / span; // one scale on every axis keeps cells cubic
    for (Unit& u : units) {
        const Vec3 q = (u.centre - lo) * scale;
        u.key = mortonKey(static_cast<std::uint32_t>(q.x()), static_cast<std::uint32_t>(q.y()), static_cast<std::uint32_t>(q.z()));
    }
    // stable: units in the same cell keep their order, so the result is a function of the state alone
    std::stable_sort(units.begin(), units.end(), [](const Unit& a, const Unit& b) { return a.key < b.key; });

    std::vector<std::int32_t> order, newIndex(static_cast<std::size_t>(n));
    order.reserve(static_cast<std::size_t>(n));
    std::vector<std::int32_t> clumpOrder;
    for (const Unit& u : units) {
        if (s.clump[u.first] >= 0) clumpOrder.push_back(s.clump[u.first]);
        for (std::int32_t m = u.first; m < u.end; ++m) {
            newIndex[static_cast<std::size_t>(m)] = static_cast<std::int32_t>(order.size());
            order.push_back(m);
        }
    }
    forEachColumn(s, RowPermutation{Table::Spheres, order});

    std::vector<std::int32_t> newClump(clumpOrder.size());
    for (std::size_t c = 0; c < clumpOrder.size(); ++c) newClump[static_cast<std::size_t>(clumpOrder[c])] = static_cast<std::int32_t>(c);
    forEachColumn(s, RowPermutation{Table::Clumps, clumpOrder});
    for (std::int32_t& c : s.clump)
        if (c >= 0) c = newClump[static_cast<std::size_t>(c)];
    // a clump's members move as one run in their own order, so its range stays a range
    for (std::int32_t& first : s.clumpBegin) first = newIndex[static_cast<std::size_t>(first)];
    for (std::int32_t& end : s.clumpEnd) end = newIndex[static_cast<std::size_t>(end - 1)] + 1;

    for (Bond& bond : s.bonds) {
        bond.i = newIndex[static_cast<std::size_t>(bond.i)];
        bond.j = newIndex[static_cast<std::size_t>(bond.j)];
        if (bond.i > bond.j) std::swap(bond.i, bond.j); // a bond has no direction of its own
    }
    for (BondBreak& record : s.breaks) {
        record.sphereI = newIndex[static_cast<std::size_t>(record.sphereI)];
        record.sphereJ = newIndex[static_cast<std::size_t>(record.sphereJ)];
    }
    return order;
}

} // namespace bdem::core
