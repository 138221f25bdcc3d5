// Saving and restoring the engine state, checking a state against its declaration, and removing
// spheres or clumps from a saved state. Everything here walks the declaration in State.h, so a column
// added there is saved, loaded, checked and filtered without an edit here.
#include "bdem/core/State.h"

#include "bdem/base/Error.h"
#include "bdem/core/Simulation.h"

#include <algorithm>
#include <bit>
#include <cmath>
#include <stdexcept>
#include <tuple>

namespace bdem::core {

const char* tableName(Table table) {
    switch (table) {
    case Table::Run: return "run";
    case Table::Materials: return "materials";
    case Table::Spheres: return "spheres";
    case Table::Clumps: return "clumps";
    case Table::Bonds: return "bonds";
    case Table::Breaks: return "breaks";
    case Table::PairRows: return "pair rows";
    case Table::Pairs: return "pairs";
    case Table::WallRows: return "wall contact rows";
    case Table::WallContacts: return "wall contacts";
    case Table::Walls: return "walls";
    case Table::MirrorPairs: return "mirror pairs";
    }
    return "?";
}

std::size_t tableRows(const State& s, Table table) {
    const std::size_t n = s.radius.size();
    switch (table) {
    case Table::Run: return 1;
    case Table::Materials: return s.materials.size();
    case Table::Spheres: return n;
    case Table::Clumps: return s.clumpMass.size();
    case Table::Bonds: return s.bonds.size();
    case Table::Breaks: return s.breaks.size();
    case Table::PairRows: return s.prepared ? n + 1 : 0;
    case Table::Pairs: return s.pairJ.size();
    case Table::WallRows: return s.prepared ? n + 1 : 0;
    case Table::WallContacts: return s.wallContactWall.size();
    case Table::Walls: return s.walls.size();
    case Table::MirrorPairs: return s.mirrorI.size();
    }
    return 0;
}

namespace {

bool isNeighbourTable(Table t) {
    return t == Table::PairRows || t == Table::Pairs || t == Table::WallRows || t == Table::WallContacts ||
           t == Table::MirrorPairs;
}

template <class T>
bool allFinite(const T& v) {
    if constexpr (std::is_same_v<T, Vec3>) return v.allFinite();
    else if constexpr (std::is_same_v<T, Quat>) return v.coeffs().allFinite();
    else if constexpr (std::is_floating_point_v<T>) return std::isfinite(v);
    else return true;
}

template <class T>
bool allAbove(const T& v, double bound, bool inclusive) {
    auto ok = [&](double x) { return inclusive ? x >= bound : x > bound; };
    if constexpr (std::is_same_v<T, Vec3>) return ok(v.x()) && ok(v.y()) && ok(v.z());
    else if constexpr (std::is_arithmetic_v<T>) return ok(static_cast<double>(v));
    else return true;
}

template <class T>
std::int64_t asInteger(const T& v) {
    if constexpr (std::is_enum_v<T>) return static_cast<std::int64_t>(static_cast<std::underlying_type_t<T>>(v));
    else if constexpr (std::is_integral_v<T>) return static_cast<std::int64_t>(v);
    else return 0;
}

template <class T>
constexpr bool isInteger = std::is_integral_v<T> || std::is_enum_v<T>;

/// Checks one column against its declaration.
struct ColumnChecker {
    const State& s;
    const std::string& source;

    [[noreturn]] void fail(const ColumnInfo& info, const std::string& what) const {
        throw InputError(source + ": table '" + tableName(info.table) + "', column '" + info.name + "': " + what +
                         " (a damaged or edited state)");
    }

    template <class C>
    void operator()(const C& column) const {
        const ColumnInfo& info = column.info;
        if (isNeighbourTable(info.table) && !s.prepared) return; // dropped on loading
        const std::size_t rows = tableRows(s, info.table), size = columnSize(column);
        const bool emptyAllowed = info.presence == Presence::Optional;
        if (size != rows && !(emptyAllowed && size == 0))
            fail(info, "has " + std::to_string(size) + " rows where the table has " + std::to_string(rows));
        for (std::size_t k = 0; k < size; ++k) check(info, columnAt(column, k), k);
    }

    template <class T>
    void check(const ColumnInfo& info, const T& v, std::size_t k) const {
        const auto row = [&] { return "row " + std::to_string(k) + " "; };
        switch (info.check) {
        case Check::Any: return;
        case Check::Finite:
            if (!allFinite(v)) fail(info, row() + "is not a finite number");
            return;
        case Check::Positive:
            if (!allFinite(v) || !allAbove(v, 0.0, false)) fail(info, row() + "must be finite and > 0");
            return;
        case Check::NonNegative:
            if (!allFinite(v) || !allAbove(v, 0.0, true)) fail(info, row() + "must be finite and >= 0");
            return;
        case Check::IndexOf:
        case Check::IndexOrNone:
            if constexpr (isInteger<T>) {
                const std::int64_t value = asInteger(v);
                const auto count = static_cast<std::int64_t>(tableRows(s, info.ref));
                const bool none = info.check == Check::IndexOrNone && value == -1;
                if (!none && (value < 0 || value >= count))
                    fail(info, row() + "is " + std::to_string(value) + ", outside the " + std::to_string(count) +
                                   " rows of table '" + tableName(info.ref) + "'");
            }
            return;
        case Check::AtMost:
            if constexpr (isInteger<T>) {
                const std::int64_t value = asInteger(v);
                if (value < 0 || value > info.limit)
                    fail(info, row() + "is " + std::to_string(value) + ", outside [0, " + std::to_string(info.limit) + "]");
            }
            return;
        case Check::RowStarts:
            if constexpr (isInteger<T>) {
                const std::int64_t value = asInteger(v);
                const auto end = static_cast<std::int64_t>(tableRows(s, info.ref));
                if (k == 0 && value != 0) fail(info, "does not start at 0");
                if (value < 0 || value > end) fail(info, row() + "is outside [0, " + std::to_string(end) + "]");
                if (k + 1 == tableRows(s, info.table) && value != end)
                    fail(info, "ends at " + std::to_string(value) + " where table '" + tableName(info.ref) + "' has " +
                                   std::to_string(end) + " rows");
            }
            return;
        }
    }
};

[[noreturn]] void failStructure(const std::string& source, const std::string& what) {
    throw InputError(source + ": " + what + " (a damaged or edited state)");
}

/// What the columns cannot say alone: clump member ranges, sorted CSR rows, facet indices.
void checkStructure(const State& s, const std::string& source) {
    const std::size_t n = s.radius.size();
    for (std::size_t c = 0; c < s.clumpMass.size(); ++c) {
        const std::int32_t begin = s.clumpBegin[c], end = s.clumpEnd[c];
        if (end <= begin || static_cast<std::size_t>(end) > n)
            failStructure(source, "table 'clumps', row " + std::to_string(c) + ": members [" + std::to_string(begin) +
                                      ", " + std::to_string(end) + ") are not a range of the " + std::to_string(n) +
                                      " spheres");
        for (std::int32_t k = begin; k < end; ++k)
            if (s.clump[k] != static_cast<std::int32_t>(c))
                failStructure(source, "table 'spheres', column 'clump', row " + std::to_string(k) + ": is " +
                                          std::to_string(s.clump[k]) + " inside the members of clump " + std::to_string(c));
        if (std::popcount(heldRotationAxes(s.clumpDofs[c])) == 1)
            failStructure(source, "table 'clumps', column 'dofs', row " + std::to_string(c) +
                                      ": holds the rotation about one axis only (two or none)");
    }
    for (std::size_t k = 0; k < n; ++k)
        if (s.clump[k] >= 0 && (k < static_cast<std::size_t>(s.clumpBegin[s.clump[k]]) ||
                                k >= static_cast<std::size_t>(s.clumpEnd[s.clump[k]])))
            failStructure(source, "table 'spheres', column 'clump', row " + std::to_string(k) +
                                      ": outside the member range of clump " + std::to_string(s.clump[k]));
    for (std::size_t b = 0; b < s.bonds.size(); ++b)
        if (s.bonds[b].i >= s.bonds[b].j)
            failStructure(source, "table 'bonds', row " + std::to_string(b) + ": sphereI must be below sphereJ");
    if (!s.prepared) return;
    for (std::size_t i = 0; i < n; ++i) {
        if (s.pairStart[i + 1] < s.pairStart[i])
            failStructure(source, "table 'pair rows', row " + std::to_string(i + 1) + ": decreases");
        for (std::int32_t p = s.pairStart[i]; p < s.pairStart[i + 1]; ++p)
            if (s.pairJ[p] <= static_cast<std::int32_t>(i) || (p > s.pairStart[i] && s.pairJ[p] <= s.pairJ[p - 1]))
                failStructure(source, "table 'pairs', column 'j', row " + std::to_string(p) +
                                          ": the partners of a sphere must be above it and in increasing order");
        if (s.wallStart[i + 1] < s.wallStart[i])
            failStructure(source, "table 'wall contact rows', row " + std::to_string(i + 1) + ": decreases");
    }
    for (std::size_t k = 0; k < s.mirrorI.size(); ++k) {
        const bool ordered = s.mirrorI[k] <= s.mirrorJ[k] &&
                             (k == 0 || std::tie(s.mirrorI[k - 1], s.mirrorJ[k - 1], s.mirrorImage[k - 1]) <
                                            std::tie(s.mirrorI[k], s.mirrorJ[k], s.mirrorImage[k]));
        if (!ordered)
            failStructure(source, "table 'mirror pairs', row " + std::to_string(k) +
                                      ": pairs must have mirrorI <= mirrorJ and come in increasing (i, j, image) order");
        if (s.mirrorImage[k] == 0 || (s.mirrorImage[k] & ~static_cast<unsigned>(s.settings.mirrorPlanes)) != 0)
            failStructure(source, "table 'mirror pairs', column 'mirrorImage', row " + std::to_string(k) + ": " +
                                      std::to_string(s.mirrorImage[k]) + " is not a set of the run's mirror planes (" +
                                      std::to_string(s.settings.mirrorPlanes) + ")");
    }
    for (std::size_t k = 0; k < s.wallContactWall.size(); ++k) {
        const Wall& wall = s.walls[s.wallContactWall[k]];
        const std::int32_t facet = s.wallContactFacet[k];
        const bool ok = wall.kind == WallKind::Plane ? facet == -1
                                                     : facet >= 0 && static_cast<std::size_t>(facet) < wall.facets.size();
        if (!ok)
            failStructure(source, "table 'wall contacts', column 'wallContactFacet', row " + std::to_string(k) + ": facet " +
                                      std::to_string(facet) + " does not exist on wall '" + wall.name + "'");
    }
}

/// Keeps the rows where keep[r] of every column of one structure-of-arrays table.
struct RowFilter {
    Table table;
    const std::vector<bool>& keep;
    template <class T>
    void operator()(Column<T> column) const {
        if (column.info.table != table || column.values.size() != keep.size()) return; // empty optional columns stay empty
        std::size_t out = 0;
        for (std::size_t k = 0; k < keep.size(); ++k)
            if (keep[k]) column.values[out++] = column.values[k];
        column.values.resize(out);
    }
    template <class Row, class T>
    void operator()(const Field<Row, T>&) const {}
    template <class T>
    void operator()(const Value<T>&) const {}
};

void filterRows(State& s, Table table, const std::vector<bool>& keep) { forEachColumn(s, RowFilter{table, keep}); }

/// Appends a zero row to the filled columns of one table.
struct Append {
    Table table;
    std::size_t rows;
    template <class T>
    void operator()(Column<T> column) const {
        if (column.info.table != table) return;
        const bool filled = column.info.presence == Presence::Always || (rows > 0 && column.values.size() == rows);
        if (filled) column.values.push_back(zeroOf<T>());
    }
    template <class Row, class T>
    void operator()(const Field<Row, T>& field) const {
        if (field.info.table == table) throw std::logic_error("appendRow: table of records; push a record instead");
    }
    template <class T>
    void operator()(const Value<T>&) const {}
};

/// Empties the optional (ledger) columns.
struct Clear {
    template <class T>
    void operator()(Column<T> column) const {
        if (column.info.presence == Presence::Optional) column.values.clear();
    }
    template <class Row, class T>
    void operator()(const Field<Row, T>&) const {}
    template <class T>
    void operator()(const Value<T>&) const {}
};

/// Empties the neighbour tables.
struct Drop {
    template <class T>
    void operator()(Column<T> column) const {
        if (isNeighbourTable(column.info.table)) column.values.clear();
    }
    template <class Row, class T>
    void operator()(const Field<Row, T>&) const {}
    template <class T>
    void operator()(const Value<T>&) const {}
};

} // namespace

void validateState(const State& state, const std::string& source) {
    forEachColumn(state, ColumnChecker{state, source});
    checkStructure(state, source);
}

void appendRow(State& s, Table table) {
    const std::size_t rows = tableRows(s, table);
    forEachColumn(s, Append{table, rows});
}

namespace {
struct ShrinkToFit {
    template <class T>
    void operator()(Column<T> column) const {
        column.values.shrink_to_fit();
    }
    // a record table is visited once per field: shrinking it again is a no-op
    template <class Row, class T>
    void operator()(const Field<Row, T>& field) const {
        field.rows.shrink_to_fit();
    }
    template <class T>
    void operator()(const Value<T>&) const {}
};
} // namespace

void shrinkToFit(State& s) { forEachColumn(s, ShrinkToFit{}); }

void clearLedger(State& s) {
    forEachColumn(s, Clear{});
    s.energyStarted = false;
    s.rebaselineEnergy = false;
    s.previousKeptAt = -1;
}

void keepClumpRows(State& s, const std::vector<bool>& keep) {
    if (keep.size() != s.clumpMass.size()) throw std::logic_error("keepClumpRows: one entry per clump is needed");
    std::vector<std::int32_t> newClump(keep.size(), -1);
    std::int32_t kept = 0;
    for (std::size_t c = 0; c < keep.size(); ++c)
        if (keep[c]) newClump[c] = kept++;
    filterRows(s, Table::Clumps, keep);
    for (std::int32_t& c : s.clump)
        if (c >= 0) c = newClump[c];
}

void dropNeighbourTables(State& s) {
    forEachColumn(s, Drop{});
    // the step limit's warm start too: it belongs to the bodies and contacts of the run before
    for (auto* mode : {&s.stepModeTranslation, &s.stepModeRotation, &s.clumpStepModeTranslation, &s.clumpStepModeRotation})
        mode->clear();
    s.prepared = false;
}

State Simulation::saveState() const {
    if (inertiaScaled())
        throw std::logic_error("saveState: the masses are density-scaled; call removeInertiaScaling() first");
    State s = st_;
    s.prepared = ready_;
    if (!ready_) {
        // the neighbour tables are stale until the next step rebuilds them
        s.positionAtBuild = s.position;
        forEachColumn(s, Drop{});
    }
    return s;
}

void Simulation::loadState(const State& s) {
    validateState(s);
    *this = Simulation();
    setSettings(s.settings);
    st_ = s;
    st_.rebaselineEnergy = false;
    const std::size_t n = st_.radius.size();
    deriveBondsAndFreeSpheres();
    rebuildLaws();
    if (!s.prepared) {
        // the first step prepares everything, as for a new scene: no history is carried into it from
        // neighbour tables that may belong to other spheres or walls (after keepSpheres or a wall change)
        dropNeighbourTables(st_);
        return;
    }
    // A state saved while the ledger was off has none of its columns: the ledger starts afresh at the
    // next step, which prepares the run again (as switching the ledger on does).
    const bool ledgerComplete = st_.previousVelocity.size() == n && st_.accFriction.size() == n &&
                                st_.clumpPreviousPosition.size() == st_.clumpMass.size();
    if (st_.settings.trackEnergy && !ledgerComplete && n > 0) {
        clearLedger(st_);
        return;
    }
    buildReverseIndex();
    computePeriodicShifts(st_.positionAtBuild);
    balanceWork();
    ready_ = true;
    if (s.rebaselineEnergy) rebaselineEnergy();
}

void Simulation::buildReverseIndex() {
    const std::size_t n = st_.radius.size(), pairs = st_.pairJ.size();
    revStart_.assign(n + 1, 0);
    for (std::size_t p = 0; p < pairs; ++p) ++revStart_[st_.pairJ[p] + 1];
    for (std::size_t k = 0; k < n; ++k) revStart_[k + 1] += revStart_[k];
}

void Simulation::deriveBondsAndFreeSpheres() {
    const std::size_t n = st_.radius.size();
    brokenTension_ = brokenShear_ = 0;
    for (const BondBreak& b : st_.breaks) (b.mode == BondState::BrokenShear ? brokenShear_ : brokenTension_)++;
    bondPartners_.assign(n, {});
    for (const Bond& b : st_.bonds) bondPartners_[b.i].push_back(b.j);
    freeSpheres_.clear();
    for (std::size_t k = 0; k < n; ++k)
        if (st_.clump[k] < 0) freeSpheres_.push_back(static_cast<std::int32_t>(k));
}

State keepSpheres(const State& in, const std::vector<bool>& keep) {
    const std::size_t n = in.radius.size();
    if (keep.size() != n) throw InputError("keepSpheres: the mask must have one entry per sphere");
    for (std::size_t c = 0; c < in.clumpMass.size(); ++c)
        for (int k = in.clumpBegin[c] + 1; k < in.clumpEnd[c]; ++k)
            if (keep[k] != keep[in.clumpBegin[c]])
                throw InputError("keepSpheres: clump " + std::to_string(c) + " would be split; keep or drop it whole");

    std::vector<std::int32_t> newIndex(n, -1);
    std::int32_t kept = 0;
    for (std::size_t k = 0; k < n; ++k)
        if (keep[k]) newIndex[k] = kept++;

    State out = in;
    filterRows(out, Table::Spheres, keep);

    std::vector<bool> keepClump(in.clumpMass.size());
    for (std::size_t c = 0; c < keepClump.size(); ++c) keepClump[c] = keep[in.clumpBegin[c]];
    keepClumpRows(out, keepClump);
    for (std::int32_t& first : out.clumpBegin) first = newIndex[first];
    for (std::int32_t& end : out.clumpEnd) end = newIndex[end - 1] + 1;

    // bonds and their break records
    std::vector<std::int32_t> newBond(in.bonds.size(), -1);
    out.bonds.clear();
    for (std::size_t b = 0; b < in.bonds.size(); ++b) {
        const Bond& bond = in.bonds[b];
        if (!keep[bond.i] || !keep[bond.j]) continue;
        newBond[b] = static_cast<std::int32_t>(out.bonds.size());
        Bond moved = bond;
        moved.i = newIndex[bond.i];
        moved.j = newIndex[bond.j];
        out.bonds.push_back(moved);
    }
    out.breaks.clear();
    for (const BondBreak& record : in.breaks) {
        if (record.bond < 0 || newBond[record.bond] < 0) continue;
        BondBreak moved = record;
        moved.bond = newBond[record.bond];
        moved.sphereI = newIndex[record.sphereI];
        moved.sphereJ = newIndex[record.sphereJ];
        out.breaks.push_back(moved);
    }

    // What left took its energy with it: the ledger starts afresh from what stays.
    if (in.prepared) out.rebaselineEnergy = true;
    else out.energyStarted = false;
    if (!in.prepared) return out;

    // candidate pairs and wall contacts keep their history
    std::vector<bool> keepPair(in.pairJ.size()), keepWallContact(in.wallContactWall.size());
    out.pairStart.assign(1, 0);
    out.wallStart.assign(1, 0);
    std::int32_t pairsKept = 0, wallContactsKept = 0;
    for (std::size_t i = 0; i < n; ++i) {
        if (!keep[i]) continue;
        for (int p = in.pairStart[i]; p < in.pairStart[i + 1]; ++p)
            if (keep[in.pairJ[p]]) {
                keepPair[p] = true;
                ++pairsKept;
            }
        for (int k = in.wallStart[i]; k < in.wallStart[i + 1]; ++k) {
            keepWallContact[k] = true;
            ++wallContactsKept;
        }
        out.pairStart.push_back(pairsKept);
        out.wallStart.push_back(wallContactsKept);
    }
    std::vector<bool> keepMirror(in.mirrorI.size());
    for (std::size_t k = 0; k < keepMirror.size(); ++k) keepMirror[k] = keep[in.mirrorI[k]] && keep[in.mirrorJ[k]];
    filterRows(out, Table::Pairs, keepPair);
    filterRows(out, Table::WallContacts, keepWallContact);
    filterRows(out, Table::MirrorPairs, keepMirror);
    for (std::int32_t& i : out.mirrorI) i = newIndex[i];
    for (std::int32_t& j : out.mirrorJ) j = newIndex[j];
    for (std::int32_t& j : out.pairJ) j = newIndex[j];
    for (std::int32_t& b : out.pairBond)
        if (b >= 0) b = newBond[b];
    return out;
}

} // namespace bdem::core
