#include "bdem/caseio/StateFile.h"

#include "bdem/base/Checksum.h"
#include "bdem/base/Error.h"
#include "bdem/caseio/CaseDirectory.h"

#include <vtkCellArray.h>
#include <vtkCellData.h>
#include <vtkDoubleArray.h>
#include <vtkFieldData.h>
#include <vtkIdList.h>
#include <vtkIntArray.h>
#include <vtkMultiBlockDataSet.h>
#include <vtkNew.h>
#include <vtkPointData.h>
#include <vtkPoints.h>
#include <vtkPolyData.h>
#include <vtkSmartPointer.h>
#include <vtkStringArray.h>
#include <vtkTypeInt64Array.h>
#include <vtkTypeUInt64Array.h>
#include <vtkUnsignedCharArray.h>
#include <vtkXMLMultiBlockDataReader.h>
#include <vtkXMLPolyDataReader.h>
#include <vtkXMLPolyDataWriter.h>

#include <cmath>
#include <fstream>
#include <limits>
#include <map>
#include <sstream>

namespace bdem::caseio {

namespace fs = std::filesystem;
using core::Quat;
using core::Vec3;

namespace {

// ---- column types as VTK arrays ------------------------------------------------------------------------

/// How a column type is stored: the value type of its VTK array and the number of components.
template <class T>
struct Stored {
    using type = T;
    static constexpr int components = 1;
};
template <>
struct Stored<Vec3> {
    using type = double;
    static constexpr int components = 3;
};
template <>
struct Stored<Quat> {
    using type = double;
    static constexpr int components = 4;
};
template <>
struct Stored<bool> {
    using type = std::uint8_t;
    static constexpr int components = 1;
};
template <class T>
    requires std::is_enum_v<T>
struct Stored<T> {
    using type = std::underlying_type_t<T>;
    static constexpr int components = 1;
};

template <class V>
vtkSmartPointer<vtkDataArray> newArrayOf() {
    if constexpr (std::is_same_v<V, double>) return vtkSmartPointer<vtkDoubleArray>::New();
    else if constexpr (std::is_same_v<V, std::int32_t>) return vtkSmartPointer<vtkIntArray>::New();
    else if constexpr (std::is_same_v<V, std::int64_t>) return vtkSmartPointer<vtkTypeInt64Array>::New();
    else if constexpr (std::is_same_v<V, std::uint64_t>) return vtkSmartPointer<vtkTypeUInt64Array>::New();
    else if constexpr (std::is_same_v<V, std::uint8_t>) return vtkSmartPointer<vtkUnsignedCharArray>::New();
    else static_assert(sizeof(V) == 0, "no VTK array for this column type");
}

// The files hold no infinities (an unbounded guard box is one): ParaView 5.11 cannot parse the range
// information VTK writes for them. Infinity is written as 1e150, whose square VTK's vector-norm range
// still holds, and anything at least that large is read back as infinity; no physical value of a state
// comes near it.
constexpr double kFileInfinity = 1e150;
inline double toFile(double x) {
    if (x == INFINITY) return kFileInfinity;
    if (x == -INFINITY) return -kFileInfinity;
    return x;
}
inline double fromFile(double x) {
    if (x >= kFileInfinity) return INFINITY;
    if (x <= -kFileInfinity) return -INFINITY;
    return x;
}

template <class T>
void component(const T& v, int c, typename Stored<T>::type& out) {
    if constexpr (std::is_same_v<T, Vec3>) out = toFile(v[c]);
    else if constexpr (std::is_same_v<T, Quat>) out = toFile(v.coeffs()[c]);
    else if constexpr (std::is_same_v<T, double>) out = toFile(v);
    else out = static_cast<typename Stored<T>::type>(v);
}
template <class T>
void setComponent(T& v, int c, typename Stored<T>::type in) {
    if constexpr (std::is_same_v<T, Vec3>) v[c] = fromFile(in);
    else if constexpr (std::is_same_v<T, Quat>) v.coeffs()[c] = fromFile(in);
    else if constexpr (std::is_same_v<T, double>) v = fromFile(in);
    else v = static_cast<T>(in);
}

/// A VTK array holding values[k] for k < count, read through get(k).
template <class T, class Get>
vtkSmartPointer<vtkAbstractArray> makeArray(const std::string& name, std::size_t count, Get&& get) {
    if constexpr (std::is_same_v<T, std::string>) {
        auto a = vtkSmartPointer<vtkStringArray>::New();
        a->SetName(name.c_str());
        a->SetNumberOfValues(static_cast<vtkIdType>(count));
        for (std::size_t k = 0; k < count; ++k) a->SetValue(static_cast<vtkIdType>(k), get(k));
        return a;
    } else {
        using V = typename Stored<T>::type;
        constexpr int nc = Stored<T>::components;
        auto a = newArrayOf<V>();
        a->SetName(name.c_str());
        a->SetNumberOfComponents(nc);
        a->SetNumberOfTuples(static_cast<vtkIdType>(count));
        V* out = static_cast<V*>(a->GetVoidPointer(0));
        for (std::size_t k = 0; k < count; ++k)
            for (int c = 0; c < nc; ++c) component(get(k), c, out[k * nc + c]);
        return a;
    }
}

template <class T>
vtkSmartPointer<vtkAbstractArray> makeArray(const std::string& name, const std::vector<T>& values) {
    return makeArray<T>(name, values.size(), [&](std::size_t k) -> const T& { return values[k]; });
}

/// The values of a named array, exactly as written (same type and components), or nothing if absent.
/// Throws InputError naming the file and array when it is there with another type or shape.
template <class T>
bool readArray(vtkFieldData* data, const std::string& name, const std::string& file, std::vector<T>& out) {
    vtkAbstractArray* abstract = data->GetAbstractArray(name.c_str());
    if (!abstract) return false;
    if constexpr (std::is_same_v<T, std::string>) {
        auto* a = vtkStringArray::SafeDownCast(abstract);
        if (!a) throw InputError("state file '" + file + "': array '" + name + "' is not a string array");
        out.resize(static_cast<std::size_t>(a->GetNumberOfValues()));
        for (std::size_t k = 0; k < out.size(); ++k) out[k] = a->GetValue(static_cast<vtkIdType>(k));
    } else {
        using V = typename Stored<T>::type;
        constexpr int nc = Stored<T>::components;
        auto expected = newArrayOf<V>();
        auto* a = vtkDataArray::SafeDownCast(abstract);
        if (!a || a->GetDataType() != expected->GetDataType() || a->GetNumberOfComponents() != nc)
            throw InputError("state file '" + file + "': array '" + name + "' is not a " + std::to_string(nc) +
                             "-component " + expected->GetDataTypeAsString() + " array");
        const auto count = static_cast<std::size_t>(a->GetNumberOfTuples());
        const V* in = static_cast<const V*>(a->GetVoidPointer(0));
        out.assign(count, core::zeroOf<T>());
        for (std::size_t k = 0; k < count; ++k) {
            T value = core::zeroOf<T>(); // a local, since std::vector<bool> hands out proxies
            for (int c = 0; c < nc; ++c) setComponent(value, c, in[k * nc + c]);
            out[k] = value;
        }
    }
    return true;
}

// ---- where each table lives in the state files ---------------------------------------------------------

enum class Where { Points, Cells, Field };
struct Placement {
    const char* file;
    Where where;
};

Placement placementOf(core::Table table) {
    using core::Table;
    switch (table) {
    case Table::Run:
    case Table::Materials: return {"spheres.vtp", Where::Field};
    case Table::Spheres: return {"spheres.vtp", Where::Points};
    case Table::Clumps: return {"clumps.vtp", Where::Points};
    case Table::Bonds: return {"bonds.vtp", Where::Cells};
    case Table::Breaks: return {"breaks.vtp", Where::Points};
    case Table::Pairs: return {"contacts.vtp", Where::Cells};
    case Table::PairRows:
    case Table::WallRows:
    case Table::WallContacts:
    case Table::MirrorPairs: return {"contacts.vtp", Where::Field};
    case Table::Walls: return {"walls.vtp", Where::Field};
    }
    return {"spheres.vtp", Where::Field};
}

constexpr const char* kStateFiles[] = {"spheres.vtp", "clumps.vtp", "bonds.vtp", "breaks.vtp", "contacts.vtp", "walls.vtp"};
/// Version of the state files' layout; readers refuse others by name.
constexpr std::int64_t kFormatVersion = 4;
constexpr const char* kManifest = "state.sums";

vtkFieldData* dataAt(vtkPolyData* data, Where where) {
    switch (where) {
    case Where::Points: return data->GetPointData();
    case Where::Cells: return data->GetCellData();
    case Where::Field: return data->GetFieldData();
    }
    return data->GetFieldData();
}

/// A table whose rows are points of its file takes its "position" column as the points themselves.
bool isPointsColumn(const core::ColumnInfo& info) {
    return placementOf(info.table).where == Where::Points && std::string(info.name) == "position";
}

// ---- geometry for ParaView ----------------------------------------------------------------------------

vtkSmartPointer<vtkPoints> makePoints(const std::vector<Vec3>& x) {
    auto points = vtkSmartPointer<vtkPoints>::New();
    points->SetDataTypeToDouble();
    points->SetNumberOfPoints(static_cast<vtkIdType>(x.size()));
    for (std::size_t k = 0; k < x.size(); ++k) points->SetPoint(static_cast<vtkIdType>(k), x[k].data());
    return points;
}

vtkSmartPointer<vtkCellArray> makeVertices(std::size_t n) {
    auto cells = vtkSmartPointer<vtkCellArray>::New();
    for (std::size_t k = 0; k < n; ++k) {
        const vtkIdType id = static_cast<vtkIdType>(k);
        cells->InsertNextCell(1, &id);
    }
    return cells;
}

void writePolyData(const fs::path& file, vtkPolyData* data) {
    fs::create_directories(file.parent_path());
    const fs::path temp = hiddenSibling(file, ".tmp-");
    vtkNew<vtkXMLPolyDataWriter> writer;
    writer->SetFileName(temp.string().c_str());
    writer->SetInputData(data);
    // Inline base64 arrays, not an appended data section: VTK's parser stops expat in the middle of the
    // document at <AppendedData>, which the expat of Debian 12's ParaView 5.11 (with its reparse deferral)
    // does not survive ("not well-formed (invalid token)" or "junk after document element"). Inline
    // arrays keep the file plain XML, at a third more bytes.
    writer->SetDataModeToBinary();
    writer->SetCompressorTypeToZLib();
    writer->SetHeaderTypeToUInt64();
    if (writer->Write() != 1) throw Error("cannot write '" + temp.string() + "' (disk full or no permission?)");
    renameStep(temp, file);
}

vtkSmartPointer<vtkPolyData> readPolyData(const fs::path& file) {
    if (!fs::is_regular_file(file)) throw InputError("state file '" + file.string() + "' is missing");
    vtkNew<vtkXMLPolyDataReader> reader;
    if (!reader->CanReadFile(file.string().c_str()))
        throw InputError("state file '" + file.string() + "' is not a readable VTK XML PolyData file");
    reader->SetFileName(file.string().c_str());
    // VTK would print its own error lines for a damaged file; the InputError below says it once.
    const int display = vtkObject::GetGlobalWarningDisplay();
    vtkObject::GlobalWarningDisplayOff();
    reader->Update();
    vtkObject::SetGlobalWarningDisplay(display);
    if (reader->GetErrorCode() != 0 || !reader->GetOutput())
        throw InputError("state file '" + file.string() + "' could not be read (truncated or corrupt)");
    auto out = vtkSmartPointer<vtkPolyData>::New();
    out->ShallowCopy(reader->GetOutput());
    return out;
}

std::vector<Vec3> pointsOf(vtkPolyData* data) {
    std::vector<Vec3> x(static_cast<std::size_t>(data->GetNumberOfPoints()));
    for (std::size_t k = 0; k < x.size(); ++k) data->GetPoint(static_cast<vtkIdType>(k), x[k].data());
    return x;
}

/// Lines between sphere centres (bonds, candidate pairs), for display.
vtkSmartPointer<vtkCellArray> makeLines(const std::vector<std::pair<std::int32_t, std::int32_t>>& ends) {
    auto lines = vtkSmartPointer<vtkCellArray>::New();
    for (const auto& [i, j] : ends) {
        const vtkIdType ids[2] = {i, j};
        lines->InsertNextCell(2, ids);
    }
    return lines;
}

/// Walls as polygons to look at: a plane as a square of the scene's size, a mesh as its facets.
void addWallGeometry(const core::State& s, vtkPolyData* data) {
    std::vector<Vec3> corners;
    vtkNew<vtkCellArray> polygons;
    std::vector<std::int32_t> cellWall;
    Vec3 lo = Vec3::Constant(INFINITY), hi = Vec3::Constant(-INFINITY);
    for (const Vec3& x : s.position) {
        lo = lo.cwiseMin(x);
        hi = hi.cwiseMax(x);
    }
    const bool anySphere = !s.position.empty();
    const double span = anySphere ? (hi - lo).norm() : 1.0;
    for (std::size_t w = 0; w < s.walls.size(); ++w) {
        const core::Wall& wall = s.walls[w];
        if (wall.kind == core::WallKind::Plane) {
            const Vec3 centre = anySphere ? Vec3(0.5 * (lo + hi)) : wall.point;
            const Vec3 foot = centre - (centre - wall.point).dot(wall.normal) * wall.normal;
            const Vec3 u = wall.normal.unitOrthogonal(), v = wall.normal.cross(u);
            const vtkIdType first = static_cast<vtkIdType>(corners.size());
            for (const auto& [a, b] : {std::pair{-1, -1}, {1, -1}, {1, 1}, {-1, 1}})
                corners.push_back(foot + 0.6 * span * (a * u + b * v));
            const vtkIdType ids[4] = {first, first + 1, first + 2, first + 3};
            polygons->InsertNextCell(4, ids);
            cellWall.push_back(static_cast<std::int32_t>(w));
        } else {
            for (const auto& facet : wall.facets) {
                const vtkIdType first = static_cast<vtkIdType>(corners.size());
                for (const Vec3& x : facet) corners.push_back(x);
                const vtkIdType ids[3] = {first, first + 1, first + 2};
                polygons->InsertNextCell(3, ids);
                cellWall.push_back(static_cast<std::int32_t>(w));
            }
        }
    }
    data->SetPoints(makePoints(corners));
    data->SetPolys(polygons);
    data->GetCellData()->AddArray(makeArray("wall", cellWall));
}

// ---- the state: the declared columns, file by file ----------------------------------------------------

/// Adds every declared column that lives in `file` to its place in `data`.
struct ColumnWriter {
    const std::string& file;
    vtkPolyData* data;

    template <class C>
    void operator()(const C& column) const {
        const core::ColumnInfo& info = column.info;
        const Placement place = placementOf(info.table);
        if (file != place.file || isPointsColumn(info)) return;
        if (info.presence == core::Presence::Optional && core::columnSize(column) == 0) return;
        using T = std::decay_t<decltype(core::columnAt(column, 0))>;
        dataAt(data, place.where)
            ->AddArray(makeArray<T>(info.name, core::columnSize(column),
                                    [&](std::size_t k) -> const T& { return core::columnAt(column, k); }));
    }
};

/// Reads every declared column of `file` back; a record table's fields must agree in length.
struct ColumnReader {
    const std::string& file;
    vtkPolyData* data;
    std::map<core::Table, std::size_t>& recordRows;

    [[noreturn]] void fail(const core::ColumnInfo& info, const std::string& what) const {
        throw InputError("state file '" + file + "': table '" + core::tableName(info.table) + "', column '" + info.name +
                         "' " + what);
    }

    template <class C>
    void operator()(C column) const {
        const core::ColumnInfo& info = column.info;
        const Placement place = placementOf(info.table);
        if (fs::path(file).filename() != place.file) return;
        using T = std::decay_t<decltype(core::columnAt(column, 0))>;
        std::vector<T> values;
        if (isPointsColumn(info)) {
            if constexpr (std::is_same_v<T, Vec3>) values = pointsOf(data);
        } else if (!readArray(dataAt(data, place.where), info.name, file, values)) {
            if (info.presence == core::Presence::Optional) return;
            fail(info, "is missing");
        }
        if constexpr (!std::is_same_v<C, core::Column<T>>) {
            // records and run values: every field of a table gives the same number of rows
            const auto [it, first] = recordRows.emplace(info.table, values.size());
            if (!first && it->second != values.size())
                fail(info, "has " + std::to_string(values.size()) + " rows where the table's other columns have " +
                               std::to_string(it->second));
            if (info.table == core::Table::Run && values.size() != 1) fail(info, "must hold exactly one value");
        }
        core::assignColumn(column, std::move(values));
    }
};

std::vector<std::pair<std::int32_t, std::int32_t>> pairEnds(const core::State& s) {
    std::vector<std::pair<std::int32_t, std::int32_t>> ends;
    if (!s.prepared) return ends;
    for (std::size_t i = 0; i + 1 < s.pairStart.size(); ++i)
        for (int p = s.pairStart[i]; p < s.pairStart[i + 1]; ++p) ends.emplace_back(static_cast<std::int32_t>(i), s.pairJ[p]);
    return ends;
}

/// The polydata of one state file: its display geometry, the display-only arrays and the columns.
vtkSmartPointer<vtkPolyData> stateFileData(const std::string& file, const core::State& s, const StateExtras& extras) {
    auto data = vtkSmartPointer<vtkPolyData>::New();
    if (file == "spheres.vtp") {
        data->SetPoints(makePoints(s.position));
        data->SetVerts(makeVertices(s.position.size()));
        vtkFieldData* f = data->GetFieldData();
        f->AddArray(makeArray("formatVersion", std::vector<std::int64_t>{kFormatVersion}));
        for (const auto& [name, values] : extras.numbers) f->AddArray(makeArray("extra:" + name, values));
        if (!extras.rng.empty()) f->AddArray(makeArray("rngState", extras.rng));
    } else if (file == "clumps.vtp") {
        data->SetPoints(makePoints(s.clumpPosition));
        data->SetVerts(makeVertices(s.clumpPosition.size()));
    } else if (file == "bonds.vtp") {
        data->SetPoints(makePoints(s.position));
        std::vector<std::pair<std::int32_t, std::int32_t>> ends;
        for (const core::Bond& b : s.bonds) ends.emplace_back(b.i, b.j);
        data->SetLines(makeLines(ends));
        // the force an intact bond carries is its pair's contact force (zero for broken bonds)
        std::vector<Vec3> force(s.bonds.size(), Vec3::Zero());
        for (std::size_t p = 0; p < s.pairBond.size(); ++p)
            if (s.pairBond[p] >= 0 && static_cast<std::size_t>(s.pairBond[p]) < force.size()) force[s.pairBond[p]] = s.pairForce[p];
        std::vector<double> magnitude;
        for (const Vec3& f : force) magnitude.push_back(f.norm());
        data->GetCellData()->AddArray(makeArray("force", force));
        data->GetCellData()->AddArray(makeArray("forceMagnitude", magnitude));
    } else if (file == "breaks.vtp") {
        std::vector<Vec3> where;
        for (const core::BondBreak& b : s.breaks) where.push_back(b.position);
        data->SetPoints(makePoints(where));
        data->SetVerts(makeVertices(where.size()));
    } else if (file == "contacts.vtp") {
        data->SetPoints(makePoints(s.position));
        data->SetLines(makeLines(pairEnds(s)));
        std::vector<double> magnitude;
        if (s.prepared)
            for (const Vec3& f : s.pairForce) magnitude.push_back(f.norm());
        data->GetCellData()->AddArray(makeArray("forceMagnitude", magnitude));
    } else if (file == "walls.vtp") {
        addWallGeometry(s, data);
        // the facets of mesh walls, flattened beside the wall table
        std::vector<std::int32_t> facetWall;
        std::vector<Vec3> corner[3];
        for (std::size_t w = 0; w < s.walls.size(); ++w)
            for (const auto& facet : s.walls[w].facets) {
                facetWall.push_back(static_cast<std::int32_t>(w));
                for (int c = 0; c < 3; ++c) corner[c].push_back(facet[c]);
            }
        vtkFieldData* f = data->GetFieldData();
        f->AddArray(makeArray("facetWall", facetWall));
        for (int c = 0; c < 3; ++c) f->AddArray(makeArray("facetCorner" + std::to_string(c), corner[c]));
    }
    core::forEachColumn(s, ColumnWriter{file, data});
    return data;
}

void readFacets(vtkPolyData* data, const std::string& file, core::State& s) {
    std::vector<std::int32_t> facetWall;
    std::vector<Vec3> corner[3];
    bool complete = readArray(data->GetFieldData(), "facetWall", file, facetWall);
    for (int c = 0; c < 3; ++c)
        complete = readArray(data->GetFieldData(), "facetCorner" + std::to_string(c), file, corner[c]) && complete;
    if (!complete) throw InputError("state file '" + file + "': the facet table is missing");
    for (int c = 0; c < 3; ++c)
        if (corner[c].size() != facetWall.size())
            throw InputError("state file '" + file + "': the facet table's columns differ in length");
    for (std::size_t k = 0; k < facetWall.size(); ++k) {
        if (facetWall[k] < 0 || static_cast<std::size_t>(facetWall[k]) >= s.walls.size())
            throw InputError("state file '" + file + "': facet " + std::to_string(k) + " names wall " +
                             std::to_string(facetWall[k]) + ", which does not exist");
        s.walls[facetWall[k]].facets.push_back({corner[0][k], corner[1][k], corner[2][k]});
    }
}

/// The manifest: size and checksum of every state file, and a checksum of the manifest's own lines.
void writeManifest(const fs::path& folder) {
    std::string body = "# BallastDEM state files: bytes and checksum of each; readers verify them before parsing\n";
    body += "formatVersion " + std::to_string(kFormatVersion) + "\n";
    for (const char* file : kStateFiles) body += std::string(file) + " " + fileDigest(folder / file) + "\n";
    body += "state.vtm " + fileDigest(folder / "state.vtm") + "\n";
    char hex[17];
    std::snprintf(hex, sizeof hex, "%016llx", static_cast<unsigned long long>(checksum64(body)));
    writeFileAtomically(folder / kManifest, body + "manifest " + hex + "\n");
}

void verifyManifest(const fs::path& folder) {
    const fs::path manifest = folder / kManifest;
    if (!fs::is_regular_file(manifest)) {
        if (fs::is_regular_file(folder / "spheres.vtp"))
            throw InputError("state '" + folder.string() + "' has no " + kManifest +
                             ": it was written by state format 1 (before the declared tables); this version reads format " +
                             std::to_string(kFormatVersion) + ". Run the tool that made it again");
        throw InputError("state '" + folder.string() + "' is missing (no " + kManifest + ")");
    }
    std::ifstream in(manifest, std::ios::binary);
    std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    const auto last = text.rfind("manifest ");
    char hex[17];
    std::snprintf(hex, sizeof hex, "%016llx",
                  static_cast<unsigned long long>(checksum64(std::string_view(text).substr(0, last == std::string::npos ? 0 : last))));
    if (last == std::string::npos || text.substr(last) != std::string("manifest ") + hex + "\n")
        throw InputError("state file '" + manifest.string() + "' is damaged (its checksum does not match)");
    std::istringstream lines(text.substr(0, last));
    std::string line;
    std::map<std::string, std::string> digest;
    while (std::getline(lines, line)) {
        if (line.empty() || line[0] == '#') continue;
        const auto space = line.find(' ');
        digest[line.substr(0, space)] = space == std::string::npos ? "" : line.substr(space + 1);
    }
    if (digest["formatVersion"] != std::to_string(kFormatVersion))
        throw InputError("state '" + folder.string() + "' is in state format " + digest["formatVersion"] +
                         "; this version reads format " + std::to_string(kFormatVersion) +
                         ". Run the tool that made it again");
    for (const char* file : kStateFiles) {
        const fs::path path = folder / file;
        if (!fs::is_regular_file(path)) throw InputError("state file '" + path.string() + "' is missing");
        if (fileDigest(path) != digest[file])
            throw InputError("state file '" + path.string() + "' is damaged: its size or checksum differs from " + kManifest +
                             " (" + digest[file] + "); run the tool that made it again");
    }
}

} // namespace

int stateFormatVersion() { return static_cast<int>(kFormatVersion); }

void writeState(const fs::path& folder, const core::State& s, const StateExtras& extras) {
    fs::create_directories(folder);
    for (const char* file : kStateFiles) writePolyData(folder / file, stateFileData(file, s, extras));
    // One file that opens everything in ParaView.
    const std::string index = R"(<?xml version="1.0"?>
<VTKFile type="vtkMultiBlockDataSet" version="1.0" byte_order="LittleEndian">
  <vtkMultiBlockDataSet>
    <DataSet index="0" name="spheres" file="spheres.vtp"/>
    <DataSet index="1" name="clumps" file="clumps.vtp"/>
    <DataSet index="2" name="bonds" file="bonds.vtp"/>
    <DataSet index="3" name="breaks" file="breaks.vtp"/>
    <DataSet index="4" name="contacts" file="contacts.vtp"/>
    <DataSet index="5" name="walls" file="walls.vtp"/>
  </vtkMultiBlockDataSet>
</VTKFile>
)";
    writeFileAtomically(folder / "state.vtm", index);
    writeManifest(folder);
}

core::State readState(const fs::path& folder, StateExtras* extras) {
    if (fs::is_regular_file(folder / "stageInfo")) verifyStage(folder); // a committed stage: all its files
    verifyManifest(folder);
    core::State s;
    std::map<core::Table, std::size_t> recordRows;
    for (const char* name : kStateFiles) {
        const fs::path file = folder / name;
        auto data = readPolyData(file);
        core::forEachColumn(s, ColumnReader{file.string(), data, recordRows});
        if (std::string(name) == "walls.vtp") readFacets(data, file.string(), s);
        if (std::string(name) == "spheres.vtp" && extras) {
            *extras = StateExtras{};
            vtkFieldData* fd = data->GetFieldData();
            for (int a = 0; a < fd->GetNumberOfArrays(); ++a) {
                const char* arrayName = fd->GetArrayName(a);
                if (arrayName && std::string(arrayName).rfind("extra:", 0) == 0)
                    readArray(fd, arrayName, file.string(), extras->numbers[std::string(arrayName).substr(6)]);
            }
            readArray(fd, "rngState", file.string(), extras->rng);
        }
    }
    s.settings.threads = 1; // not part of the state: results do not depend on it; the reading tool sets it
    core::validateState(s, "state '" + folder.string() + "'");
    return s;
}

unsigned stateIndexBlocks(const fs::path& folder) {
    const fs::path index = folder / "state.vtm";
    if (!fs::is_regular_file(index)) throw InputError("state index '" + index.string() + "' is missing");
    vtkNew<vtkXMLMultiBlockDataReader> reader;
    reader->SetFileName(index.string().c_str());
    reader->Update();
    auto* blocks = vtkMultiBlockDataSet::SafeDownCast(reader->GetOutput());
    if (!blocks) throw InputError("state index '" + index.string() + "' could not be read");
    unsigned withData = 0;
    for (unsigned b = 0; b < blocks->GetNumberOfBlocks(); ++b) withData += blocks->GetBlock(b) != nullptr;
    return withData;
}

// ---- other VTK outputs ---------------------------------------------------------------------------------

void writePoints(const fs::path& file, const PointSet& set) {
    vtkNew<vtkPolyData> data;
    data->SetPoints(makePoints(set.position));
    data->SetVerts(makeVertices(set.position.size()));
    vtkPointData* p = data->GetPointData();
    p->AddArray(makeArray("radius", set.radius));
    for (const auto& [name, values] : set.scalars) p->AddArray(makeArray(name, values));
    for (const auto& [name, values] : set.vectors) p->AddArray(makeArray(name, values));
    for (const auto& [name, values] : set.fieldNumbers) data->GetFieldData()->AddArray(makeArray(name, values));
    writePolyData(file, data);
}

PointSet readPoints(const fs::path& file) {
    auto data = readPolyData(file);
    PointSet set;
    set.position = pointsOf(data);
    vtkPointData* pd = data->GetPointData();
    for (int a = 0; a < pd->GetNumberOfArrays(); ++a) {
        const char* name = pd->GetArrayName(a);
        if (!name || !pd->GetArray(a)) continue;
        const int components = pd->GetArray(a)->GetNumberOfComponents();
        if (std::string(name) == "radius") readArray(pd, name, file.string(), set.radius);
        else if (components == 1) readArray(pd, name, file.string(), set.scalars[name]);
        else if (components == 3) readArray(pd, name, file.string(), set.vectors[name]);
    }
    vtkFieldData* fd = data->GetFieldData();
    for (int a = 0; a < fd->GetNumberOfArrays(); ++a)
        if (fd->GetArrayName(a) && fd->GetArray(a) && fd->GetArray(a)->GetNumberOfComponents() == 1)
            readArray(fd, fd->GetArrayName(a), file.string(), set.fieldNumbers[fd->GetArrayName(a)]);
    for (const auto& [name, values] : set.scalars)
        if (values.size() != set.position.size())
            throw InputError("point file '" + file.string() + "': array '" + name + "' does not have one value per point");
    for (const auto& [name, values] : set.vectors)
        if (values.size() != set.position.size())
            throw InputError("point file '" + file.string() + "': array '" + name + "' does not have one value per point");
    if (set.radius.size() != set.position.size())
        throw InputError("point file '" + file.string() + "' has no radius for every point");
    return set;
}

void writePolygons(const fs::path& file, const std::vector<std::vector<Vec3>>& polygons,
                   const std::string& cellArrayName, const std::vector<double>& cellValues) {
    vtkNew<vtkPolyData> data;
    std::vector<Vec3> corners;
    vtkNew<vtkCellArray> cells;
    for (const auto& polygon : polygons) {
        std::vector<vtkIdType> ids;
        for (const Vec3& x : polygon) {
            ids.push_back(static_cast<vtkIdType>(corners.size()));
            corners.push_back(x);
        }
        cells->InsertNextCell(static_cast<vtkIdType>(ids.size()), ids.data());
    }
    data->SetPoints(makePoints(corners));
    data->SetPolys(cells);
    if (!cellArrayName.empty()) {
        data->GetCellData()->AddArray(makeArray(cellArrayName, cellValues));
    }
    writePolyData(file, data);
}

void writeSeries(const fs::path& pvd, const std::vector<std::pair<double, std::string>>& entries) {
    std::string text = "<?xml version=\"1.0\"?>\n<VTKFile type=\"Collection\" version=\"0.1\">\n  <Collection>\n";
    for (const auto& [time, file] : entries)
        text += "    <DataSet timestep=\"" + formatNumber(time) + "\" file=\"" + file + "\"/>\n";
    text += "  </Collection>\n</VTKFile>\n";
    writeFileAtomically(pvd, text);
}

} // namespace bdem::caseio
