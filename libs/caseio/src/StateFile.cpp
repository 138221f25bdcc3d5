#include "bdem/caseio/StateFile.h"

#include "bdem/base/Error.h"
#include "bdem/caseio/CaseDirectory.h"

#include <unistd.h>

#include <vtkCellArray.h>
#include <vtkCellData.h>
#include <vtkDoubleArray.h>
#include <vtkFieldData.h>
#include <vtkIdList.h>
#include <vtkIntArray.h>
#include <vtkNew.h>
#include <vtkPointData.h>
#include <vtkPoints.h>
#include <vtkPolyData.h>
#include <vtkSmartPointer.h>
#include <vtkStringArray.h>
#include <vtkTypeInt64Array.h>
#include <vtkTypeUInt64Array.h>
#include <vtkUnsignedCharArray.h>
#include <vtkMultiBlockDataSet.h>
#include <vtkXMLMultiBlockDataReader.h>
#include <vtkXMLPolyDataReader.h>
#include <vtkXMLPolyDataWriter.h>

#include <fstream>

namespace bdem::caseio {

namespace fs = std::filesystem;
using core::Quat;
using core::Vec3;

namespace {

// ---- writing -------------------------------------------------------------------------------------------

template <class ArrayT, class T>
vtkSmartPointer<ArrayT> makeArray(const std::string& name, const std::vector<T>& values) {
    auto a = vtkSmartPointer<ArrayT>::New();
    a->SetName(name.c_str());
    a->SetNumberOfComponents(1);
    a->SetNumberOfTuples(static_cast<vtkIdType>(values.size()));
    for (std::size_t k = 0; k < values.size(); ++k) a->SetValue(static_cast<vtkIdType>(k), values[k]);
    return a;
}

vtkSmartPointer<vtkDoubleArray> makeArray(const std::string& name, const std::vector<Vec3>& values) {
    auto a = vtkSmartPointer<vtkDoubleArray>::New();
    a->SetName(name.c_str());
    a->SetNumberOfComponents(3);
    a->SetNumberOfTuples(static_cast<vtkIdType>(values.size()));
    for (std::size_t k = 0; k < values.size(); ++k)
        for (int c = 0; c < 3; ++c) a->SetComponent(static_cast<vtkIdType>(k), c, values[k][c]);
    return a;
}

vtkSmartPointer<vtkDoubleArray> makeArray(const std::string& name, const std::vector<Quat>& values) {
    auto a = vtkSmartPointer<vtkDoubleArray>::New();
    a->SetName(name.c_str());
    a->SetNumberOfComponents(4);
    a->SetNumberOfTuples(static_cast<vtkIdType>(values.size()));
    for (std::size_t k = 0; k < values.size(); ++k)
        for (int c = 0; c < 4; ++c) a->SetComponent(static_cast<vtkIdType>(k), c, values[k].coeffs()[c]);
    return a;
}

/// Writes typed columns into a vtkFieldData (point, cell or field data).
struct Out {
    vtkFieldData* data;
    void real(const std::string& n, const std::vector<double>& v) { data->AddArray(makeArray<vtkDoubleArray>(n, v)); }
    void vec(const std::string& n, const std::vector<Vec3>& v) { data->AddArray(makeArray(n, v)); }
    void quat(const std::string& n, const std::vector<Quat>& v) { data->AddArray(makeArray(n, v)); }
    void i32(const std::string& n, const std::vector<std::int32_t>& v) { data->AddArray(makeArray<vtkIntArray>(n, v)); }
    void i64(const std::string& n, const std::vector<std::int64_t>& v) {
        data->AddArray(makeArray<vtkTypeInt64Array>(n, v));
    }
    void u8(const std::string& n, const std::vector<std::uint8_t>& v) {
        data->AddArray(makeArray<vtkUnsignedCharArray>(n, v));
    }
    void u64(const std::string& n, const std::vector<std::uint64_t>& v) {
        data->AddArray(makeArray<vtkTypeUInt64Array>(n, v));
    }
    void one(const std::string& n, double v) { real(n, {v}); }
    void oneInt(const std::string& n, std::int64_t v) { i64(n, {v}); }
    void strings(const std::string& n, const std::vector<std::string>& v) {
        vtkNew<vtkStringArray> a;
        a->SetName(n.c_str());
        a->SetNumberOfValues(static_cast<vtkIdType>(v.size()));
        for (std::size_t k = 0; k < v.size(); ++k) a->SetValue(static_cast<vtkIdType>(k), v[k]);
        data->AddArray(a);
    }
};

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
    writer->SetDataModeToAppended();
    writer->EncodeAppendedDataOff();
    writer->SetCompressorTypeToZLib();
    writer->SetHeaderTypeToUInt64();
    if (writer->Write() != 1) throw Error("cannot write '" + temp.string() + "' (disk full or no permission?)");
    fs::rename(temp, file);
}

// ---- reading -------------------------------------------------------------------------------------------

/// Reads typed columns back; a missing array gives an empty column (the engine then checks sizes).
struct In {
    vtkFieldData* data;
    std::string file;

    vtkDataArray* array(const std::string& n, int components) const {
        vtkDataArray* a = data->GetArray(n.c_str());
        if (a && a->GetNumberOfComponents() != components)
            throw InputError("state file '" + file + "': array '" + n + "' has " +
                             std::to_string(a->GetNumberOfComponents()) + " components, expected " +
                             std::to_string(components));
        return a;
    }
    template <class T>
    std::vector<T> scalars(const std::string& n) const {
        std::vector<T> out;
        if (vtkDataArray* a = array(n, 1)) {
            out.resize(static_cast<std::size_t>(a->GetNumberOfTuples()));
            for (std::size_t k = 0; k < out.size(); ++k) out[k] = static_cast<T>(a->GetComponent(static_cast<vtkIdType>(k), 0));
        }
        return out;
    }
    std::vector<double> real(const std::string& n) const { return scalars<double>(n); }
    std::vector<std::int32_t> i32(const std::string& n) const { return scalars<std::int32_t>(n); }
    std::vector<std::uint8_t> u8(const std::string& n) const { return scalars<std::uint8_t>(n); }
    /// 64-bit integers exactly (the reader may hand back any 64-bit integer array type).
    template <class T>
    std::vector<T> exact64(const std::string& n) const {
        std::vector<T> out;
        if (vtkDataArray* a = array(n, 1)) {
            if (a->GetDataTypeSize() != 8 || a->GetDataType() == VTK_DOUBLE)
                throw InputError("state file '" + file + "': array '" + n + "' is not a 64-bit integer array");
            const T* values = static_cast<const T*>(a->GetVoidPointer(0));
            out.assign(values, values + a->GetNumberOfTuples());
        }
        return out;
    }
    std::vector<std::int64_t> i64(const std::string& n) const { return exact64<std::int64_t>(n); }
    std::vector<std::uint64_t> u64(const std::string& n) const { return exact64<std::uint64_t>(n); }
    std::vector<Vec3> vec(const std::string& n) const {
        std::vector<Vec3> out;
        if (vtkDataArray* a = array(n, 3)) {
            out.resize(static_cast<std::size_t>(a->GetNumberOfTuples()));
            for (std::size_t k = 0; k < out.size(); ++k)
                for (int c = 0; c < 3; ++c) out[k][c] = a->GetComponent(static_cast<vtkIdType>(k), c);
        }
        return out;
    }
    std::vector<Quat> quat(const std::string& n) const {
        std::vector<Quat> out;
        if (vtkDataArray* a = array(n, 4)) {
            out.resize(static_cast<std::size_t>(a->GetNumberOfTuples()));
            for (std::size_t k = 0; k < out.size(); ++k)
                for (int c = 0; c < 4; ++c) out[k].coeffs()[c] = a->GetComponent(static_cast<vtkIdType>(k), c);
        }
        return out;
    }
    double one(const std::string& n) const {
        const auto v = real(n);
        if (v.size() != 1) throw InputError("state file '" + file + "': value '" + n + "' is missing");
        return v[0];
    }
    std::int64_t oneInt(const std::string& n) const {
        const auto v = i64(n);
        if (v.size() != 1) throw InputError("state file '" + file + "': value '" + n + "' is missing");
        return v[0];
    }
    std::vector<std::string> strings(const std::string& n) const {
        std::vector<std::string> out;
        if (auto* a = vtkStringArray::SafeDownCast(data->GetAbstractArray(n.c_str())))
            for (vtkIdType k = 0; k < a->GetNumberOfValues(); ++k) out.push_back(a->GetValue(k));
        return out;
    }
};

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

Vec3 vecOf(const std::vector<Vec3>& v, std::size_t k, const std::string& what) {
    if (k >= v.size()) throw InputError("state: value '" + what + "' is missing");
    return v[k];
}

} // namespace

// ---- the state -----------------------------------------------------------------------------------------

void writeState(const fs::path& folder, const core::State& s, const StateExtras& extras) {
    fs::create_directories(folder);
    const std::size_t n = s.radius.size();

    { // spheres, with the run's scalars, settings and materials as field data
        vtkNew<vtkPolyData> data;
        data->SetPoints(makePoints(s.position));
        data->SetVerts(makeVertices(n));
        Out p{data->GetPointData()};
        p.real("radius", s.radius);
        p.vec("velocity", s.velocity);
        p.vec("spin", s.spin);
        p.vec("force", s.force);
        p.vec("torque", s.torque);
        p.vec("positionAtBuild", s.positionAtBuild);
        p.vec("memberOffset", s.memberOffset);
        p.real("mass", s.mass);
        p.real("inverseMass", s.inverseMass);
        p.real("inverseInertia", s.inverseInertia);
        p.i32("material", s.material);
        p.i32("clump", s.clump);
        p.i32("group", s.group);
        p.u8("dofs", s.dofs);
        if (!s.previousVelocity.empty()) p.vec("previousVelocity", s.previousVelocity);
        if (!s.previousSpin.empty()) p.vec("previousSpin", s.previousSpin);
        if (!s.accFriction.empty()) {
            p.real("energyFriction", s.accFriction);
            p.real("energyDashpot", s.accDashpot);
            p.real("energyBondBreak", s.accBondBreak);
            p.real("energyDamping", s.accDamping);
            p.real("energyBoundary", s.accBoundary);
        }
        Out f{data->GetFieldData()};
        f.one("time", s.time);
        f.oneInt("steps", s.steps);
        f.one("timeStep", s.timeStep);
        f.one("timeStepSafety", s.timeStepSafety);
        f.oneInt("stepsAboveCritical", s.stepsAboveCritical);
        f.oneInt("neighbourBuilds", s.neighbourBuilds);
        f.one("skin", s.skin);
        f.oneInt("rebuildPending", s.rebuildPending);
        f.oneInt("prepared", s.prepared);
        f.oneInt("energyStarted", s.energyStarted);
        f.oneInt("rebaselineEnergy", s.rebaselineEnergy);
        f.one("initialEnergy", s.initialEnergy);
        f.one("boundaryWork", s.boundaryWork);
        f.one("energyScale", s.energyScale);
        f.oneInt("previousKeptAt", s.previousKeptAt);
        const core::Settings& g = s.settings;
        f.vec("settingGravity", {g.gravity});
        f.one("settingLocalDamping", g.localDamping);
        f.one("settingNeighbourSkin", g.neighbourSkin);
        f.oneInt("settingStiffnessConvention", static_cast<int>(g.stiffnessConvention));
        f.oneInt("settingTrackEnergy", g.trackEnergy);
        f.one("settingMaxOverlapRatio", g.maxOverlapRatio);
        f.one("settingMaxEnergyResidualRatio", g.maxEnergyResidualRatio);
        f.vec("settingDomain", {g.domainMin, g.domainMax});
        f.oneInt("settingGuardInterval", g.guardInterval);
        std::vector<std::string> names;
        std::vector<double> kn, ks, mu, rho, en, es;
        for (const core::Material& m : s.materials) {
            names.push_back(m.name);
            kn.push_back(m.normalStiffness);
            ks.push_back(m.shearStiffness);
            mu.push_back(m.friction);
            rho.push_back(m.density);
            en.push_back(m.normalRestitution);
            es.push_back(m.shearRestitution);
        }
        f.strings("materialName", names);
        f.real("materialNormalStiffness", kn);
        f.real("materialShearStiffness", ks);
        f.real("materialFriction", mu);
        f.real("materialDensity", rho);
        f.real("materialNormalRestitution", en);
        f.real("materialShearRestitution", es);
        for (const auto& [name, values] : extras.numbers) f.real("extra:" + name, values);
        if (!extras.rng.empty()) f.u64("rngState", extras.rng);
        writePolyData(folder / "spheres.vtp", data);
    }

    { // clumps
        vtkNew<vtkPolyData> data;
        data->SetPoints(makePoints(s.clumpPosition));
        data->SetVerts(makeVertices(s.clumpPosition.size()));
        Out p{data->GetPointData()};
        p.vec("velocity", s.clumpVelocity);
        p.vec("spin", s.clumpSpin);
        p.vec("angularMomentum", s.clumpAngularMomentum);
        p.vec("principalInertia", s.clumpInertia);
        p.vec("force", s.clumpForce);
        p.vec("torque", s.clumpTorque);
        p.vec("externalForce", s.clumpExternalForce);
        p.vec("externalTorque", s.clumpExternalTorque);
        p.quat("orientation", s.clumpOrientation);
        p.real("mass", s.clumpMass);
        p.u8("dofs", s.clumpDofs);
        p.i32("firstMember", s.clumpBegin);
        p.i32("endMember", s.clumpEnd);
        p.real("energyDamping", s.clumpDampingAcc);
        p.real("energyWork", s.clumpWorkAcc);
        if (!s.clumpPreviousPosition.empty()) {
            p.vec("previousPosition", s.clumpPreviousPosition);
            p.vec("previousVelocity", s.clumpPreviousVelocity);
            p.quat("previousOrientation", s.clumpPreviousOrientation);
        }
        writePolyData(folder / "clumps.vtp", data);
    }

    { // bonds as lines between sphere centres
        vtkNew<vtkPolyData> data;
        data->SetPoints(makePoints(s.position));
        vtkNew<vtkCellArray> lines;
        std::vector<double> normal, shear;
        std::vector<std::uint8_t> state;
        for (const core::Bond& b : s.bonds) {
            const vtkIdType ids[2] = {b.i, b.j};
            lines->InsertNextCell(2, ids);
            normal.push_back(b.strength.normal);
            shear.push_back(b.strength.shear);
            state.push_back(static_cast<std::uint8_t>(b.state));
        }
        data->SetLines(lines);
        // the force an intact bond carries is its pair's contact force (zero for broken bonds)
        std::vector<Vec3> force(s.bonds.size(), Vec3::Zero());
        for (std::size_t p = 0; p < s.pairBond.size(); ++p)
            if (s.pairBond[p] >= 0 && static_cast<std::size_t>(s.pairBond[p]) < force.size()) force[s.pairBond[p]] = s.pairForce[p];
        std::vector<double> magnitude;
        for (const Vec3& f : force) magnitude.push_back(f.norm());
        Out c{data->GetCellData()};
        c.vec("force", force);
        c.real("forceMagnitude", magnitude);
        c.real("normalStrength", normal);
        c.real("shearStrength", shear);
        c.u8("state", state);
        writePolyData(folder / "bonds.vtp", data);
    }

    { // bond failures as points
        vtkNew<vtkPolyData> data;
        std::vector<Vec3> where;
        std::vector<double> time, normalForce, shearForce;
        std::vector<std::int64_t> step;
        std::vector<std::int32_t> bond, si, sj, group;
        std::vector<std::uint8_t> mode;
        for (const core::BondBreak& b : s.breaks) {
            where.push_back(b.position);
            time.push_back(b.time);
            step.push_back(b.step);
            bond.push_back(b.bond);
            si.push_back(b.sphereI);
            sj.push_back(b.sphereJ);
            group.push_back(b.group);
            mode.push_back(static_cast<std::uint8_t>(b.mode));
            normalForce.push_back(b.normalForce);
            shearForce.push_back(b.shearForce);
        }
        data->SetPoints(makePoints(where));
        data->SetVerts(makeVertices(where.size()));
        Out p{data->GetPointData()};
        p.real("time", time);
        p.i64("step", step);
        p.i32("bond", bond);
        p.i32("sphereI", si);
        p.i32("sphereJ", sj);
        p.i32("group", group);
        p.u8("mode", mode);
        p.real("normalForce", normalForce);
        p.real("shearForce", shearForce);
        writePolyData(folder / "breaks.vtp", data);
    }

    { // candidate pairs with history, as lines; wall contacts in the field data
        vtkNew<vtkPolyData> data;
        data->SetPoints(makePoints(s.position));
        vtkNew<vtkCellArray> lines;
        std::vector<double> magnitude;
        if (s.prepared)
            for (std::size_t i = 0; i < n; ++i)
                for (int p = s.pairStart[i]; p < s.pairStart[i + 1]; ++p) {
                    const vtkIdType ids[2] = {static_cast<vtkIdType>(i), s.pairJ[p]};
                    lines->InsertNextCell(2, ids);
                    magnitude.push_back(s.pairForce[p].norm());
                }
        data->SetLines(lines);
        Out c{data->GetCellData()};
        c.vec("force", s.pairForce);
        c.real("forceMagnitude", magnitude);
        c.vec("shear", s.pairShear);
        c.vec("torqueOnJ", s.pairTorqueJ);
        c.i32("bond", s.pairBond);
        c.i32("touching", s.pairTouching);
        c.real("rootEffectiveMass", s.pairRootEffectiveMass);
        Out f{data->GetFieldData()};
        f.i32("pairStart", s.pairStart);
        f.i32("pairJ", s.pairJ);
        f.i32("wallStart", s.wallStart);
        f.i32("wallContactWall", s.wallContactWall);
        f.i32("wallContactFacet", s.wallContactFacet);
        f.vec("wallContactShear", s.wallContactShear);
        f.vec("wallContactForce", s.wallContactForce);
        writePolyData(folder / "contacts.vtp", data);
    }

    { // walls: polygons to look at, exact description in the field data
        vtkNew<vtkPolyData> data;
        std::vector<Vec3> corners;
        vtkNew<vtkCellArray> polygons;
        std::vector<std::int32_t> cellWall;
        Vec3 lo = Vec3::Constant(INFINITY), hi = Vec3::Constant(-INFINITY);
        for (const Vec3& x : s.position) {
            lo = lo.cwiseMin(x);
            hi = hi.cwiseMax(x);
        }
        const double span = n ? (hi - lo).norm() : 1.0;
        std::vector<std::int32_t> kind, servo, facetWall;
        std::vector<std::string> names, materialNames;
        std::vector<Vec3> point, normal, velocity, servoAxis, force, moved, lastMove, facets;
        std::vector<double> kn, ks, mu, en, es, target, gain, maxSpeed;
        for (std::size_t w = 0; w < s.walls.size(); ++w) {
            const core::Wall& wall = s.walls[w];
            kind.push_back(static_cast<std::int32_t>(wall.kind));
            names.push_back(wall.name);
            point.push_back(wall.point);
            normal.push_back(wall.normal);
            materialNames.push_back(wall.material.name);
            kn.push_back(wall.material.normalStiffness);
            ks.push_back(wall.material.shearStiffness);
            mu.push_back(wall.material.friction);
            en.push_back(wall.material.normalRestitution);
            es.push_back(wall.material.shearRestitution);
            velocity.push_back(wall.velocity);
            servo.push_back(wall.servo);
            servoAxis.push_back(wall.servoAxis);
            target.push_back(wall.servoTargetForce);
            gain.push_back(wall.servoGain);
            maxSpeed.push_back(wall.servoMaxSpeed);
            force.push_back(wall.force);
            moved.push_back(wall.displacementSinceBuild);
            lastMove.push_back(wall.lastMove);
            if (wall.kind == core::WallKind::Plane) {
                // a square of the scene's size centred on the projection of the scene's centre
                const Vec3 centre = n ? Vec3(0.5 * (lo + hi)) : wall.point;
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
                    for (const Vec3& x : facet) {
                        corners.push_back(x);
                        facets.push_back(x);
                    }
                    facetWall.push_back(static_cast<std::int32_t>(w));
                    const vtkIdType ids[3] = {first, first + 1, first + 2};
                    polygons->InsertNextCell(3, ids);
                    cellWall.push_back(static_cast<std::int32_t>(w));
                }
            }
        }
        data->SetPoints(makePoints(corners));
        data->SetPolys(polygons);
        Out c{data->GetCellData()};
        c.i32("wall", cellWall);
        Out f{data->GetFieldData()};
        f.i32("wallKind", kind);
        f.strings("wallName", names);
        f.vec("wallPoint", point);
        f.vec("wallNormal", normal);
        f.strings("wallMaterialName", materialNames);
        f.real("wallNormalStiffness", kn);
        f.real("wallShearStiffness", ks);
        f.real("wallFriction", mu);
        f.real("wallNormalRestitution", en);
        f.real("wallShearRestitution", es);
        f.vec("wallVelocity", velocity);
        f.i32("wallServo", servo);
        f.vec("wallServoAxis", servoAxis);
        f.real("wallServoTarget", target);
        f.real("wallServoGain", gain);
        f.real("wallServoMaxSpeed", maxSpeed);
        f.vec("wallForce", force);
        f.vec("wallDisplacementSinceBuild", moved);
        f.vec("wallLastMove", lastMove);
        f.vec("facetVertices", facets);
        f.i32("facetWall", facetWall);
        writePolyData(folder / "walls.vtp", data);
    }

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
}

core::State readState(const fs::path& folder, StateExtras* extras) {
    core::State s;
    {
        const fs::path file = folder / "spheres.vtp";
        auto data = readPolyData(file);
        s.position = pointsOf(data);
        In p{data->GetPointData(), file.string()};
        s.radius = p.real("radius");
        s.velocity = p.vec("velocity");
        s.spin = p.vec("spin");
        s.force = p.vec("force");
        s.torque = p.vec("torque");
        s.positionAtBuild = p.vec("positionAtBuild");
        s.memberOffset = p.vec("memberOffset");
        s.mass = p.real("mass");
        s.inverseMass = p.real("inverseMass");
        s.inverseInertia = p.real("inverseInertia");
        s.material = p.i32("material");
        s.clump = p.i32("clump");
        s.group = p.i32("group");
        s.dofs = p.u8("dofs");
        s.previousVelocity = p.vec("previousVelocity");
        s.previousSpin = p.vec("previousSpin");
        s.accFriction = p.real("energyFriction");
        s.accDashpot = p.real("energyDashpot");
        s.accBondBreak = p.real("energyBondBreak");
        s.accDamping = p.real("energyDamping");
        s.accBoundary = p.real("energyBoundary");
        In f{data->GetFieldData(), file.string()};
        s.time = f.one("time");
        s.steps = f.oneInt("steps");
        s.timeStep = f.one("timeStep");
        s.timeStepSafety = f.one("timeStepSafety");
        s.stepsAboveCritical = f.oneInt("stepsAboveCritical");
        s.neighbourBuilds = f.oneInt("neighbourBuilds");
        s.skin = f.one("skin");
        s.rebuildPending = f.oneInt("rebuildPending") != 0;
        s.prepared = f.oneInt("prepared") != 0;
        s.energyStarted = f.oneInt("energyStarted") != 0;
        s.rebaselineEnergy = f.oneInt("rebaselineEnergy") != 0;
        s.initialEnergy = f.one("initialEnergy");
        s.boundaryWork = f.one("boundaryWork");
        s.energyScale = f.one("energyScale");
        s.previousKeptAt = f.oneInt("previousKeptAt");
        core::Settings& g = s.settings;
        g.gravity = vecOf(f.vec("settingGravity"), 0, "settingGravity");
        g.localDamping = f.one("settingLocalDamping");
        g.neighbourSkin = f.one("settingNeighbourSkin");
        g.stiffnessConvention = static_cast<core::StiffnessConvention>(f.oneInt("settingStiffnessConvention"));
        g.trackEnergy = f.oneInt("settingTrackEnergy") != 0;
        g.threads = 1; // not part of the state: results do not depend on it; the reading tool sets it
        g.maxOverlapRatio = f.one("settingMaxOverlapRatio");
        g.maxEnergyResidualRatio = f.one("settingMaxEnergyResidualRatio");
        const auto domain = f.vec("settingDomain");
        g.domainMin = vecOf(domain, 0, "settingDomain");
        g.domainMax = vecOf(domain, 1, "settingDomain");
        g.guardInterval = static_cast<int>(f.oneInt("settingGuardInterval"));
        const auto names = f.strings("materialName");
        const auto kn = f.real("materialNormalStiffness"), ks = f.real("materialShearStiffness"),
                   mu = f.real("materialFriction"), rho = f.real("materialDensity"),
                   en = f.real("materialNormalRestitution"), es = f.real("materialShearRestitution");
        for (const auto* column : {&kn, &ks, &mu, &rho, &en, &es})
            if (column->size() != names.size()) throw InputError("state file '" + file.string() + "': material table is incomplete");
        for (std::size_t m = 0; m < names.size(); ++m)
            s.materials.push_back(core::Material{names[m], kn[m], ks[m], mu[m], rho[m], en[m], es[m]});
        if (extras) {
            *extras = StateExtras{};
            vtkFieldData* fd = data->GetFieldData();
            for (int a = 0; a < fd->GetNumberOfArrays(); ++a) {
                const char* name = fd->GetArrayName(a);
                if (name && std::string(name).rfind("extra:", 0) == 0)
                    extras->numbers[std::string(name).substr(6)] = f.real(name);
            }
            extras->rng = f.u64("rngState");
        }
    }
    {
        const fs::path file = folder / "clumps.vtp";
        auto data = readPolyData(file);
        s.clumpPosition = pointsOf(data);
        In p{data->GetPointData(), file.string()};
        s.clumpVelocity = p.vec("velocity");
        s.clumpSpin = p.vec("spin");
        s.clumpAngularMomentum = p.vec("angularMomentum");
        s.clumpInertia = p.vec("principalInertia");
        s.clumpForce = p.vec("force");
        s.clumpTorque = p.vec("torque");
        s.clumpExternalForce = p.vec("externalForce");
        s.clumpExternalTorque = p.vec("externalTorque");
        s.clumpOrientation = p.quat("orientation");
        s.clumpMass = p.real("mass");
        s.clumpDofs = p.u8("dofs");
        s.clumpBegin = p.i32("firstMember");
        s.clumpEnd = p.i32("endMember");
        s.clumpDampingAcc = p.real("energyDamping");
        s.clumpWorkAcc = p.real("energyWork");
        s.clumpPreviousPosition = p.vec("previousPosition");
        s.clumpPreviousVelocity = p.vec("previousVelocity");
        s.clumpPreviousOrientation = p.quat("previousOrientation");
    }
    {
        const fs::path file = folder / "bonds.vtp";
        auto data = readPolyData(file);
        In c{data->GetCellData(), file.string()};
        const auto normal = c.real("normalStrength"), shear = c.real("shearStrength");
        const auto state = c.u8("state");
        vtkCellArray* lines = data->GetLines();
        const std::size_t count = lines ? static_cast<std::size_t>(lines->GetNumberOfCells()) : 0;
        if (normal.size() != count || shear.size() != count || state.size() != count)
            throw InputError("state file '" + file.string() + "': bond table is incomplete");
        vtkNew<vtkIdList> ids;
        for (std::size_t b = 0; b < count; ++b) {
            lines->GetCellAtId(static_cast<vtkIdType>(b), ids);
            core::Bond bond;
            bond.i = static_cast<std::int32_t>(ids->GetId(0));
            bond.j = static_cast<std::int32_t>(ids->GetId(1));
            bond.strength = core::BondStrength{normal[b], shear[b]};
            bond.state = static_cast<core::BondState>(state[b]);
            s.bonds.push_back(bond);
        }
    }
    {
        const fs::path file = folder / "breaks.vtp";
        auto data = readPolyData(file);
        const auto where = pointsOf(data);
        In p{data->GetPointData(), file.string()};
        const auto time = p.real("time"), normalForce = p.real("normalForce"), shearForce = p.real("shearForce");
        const auto step = p.i64("step");
        const auto bond = p.i32("bond"), si = p.i32("sphereI"), sj = p.i32("sphereJ"), group = p.i32("group");
        const auto mode = p.u8("mode");
        const std::size_t count = where.size();
        for (std::size_t size : {time.size(), normalForce.size(), shearForce.size(), step.size(), bond.size(), si.size(),
                                 sj.size(), group.size(), mode.size()})
            if (size != count) throw InputError("state file '" + file.string() + "': break table is incomplete");
        for (std::size_t k = 0; k < count; ++k)
            s.breaks.push_back(core::BondBreak{time[k], step[k], bond[k], si[k], sj[k], group[k],
                                               static_cast<core::BondState>(mode[k]), where[k], normalForce[k],
                                               shearForce[k]});
    }
    {
        const fs::path file = folder / "contacts.vtp";
        auto data = readPolyData(file);
        In c{data->GetCellData(), file.string()};
        s.pairForce = c.vec("force");
        s.pairShear = c.vec("shear");
        s.pairTorqueJ = c.vec("torqueOnJ");
        s.pairBond = c.i32("bond");
        s.pairTouching = c.i32("touching");
        s.pairRootEffectiveMass = c.real("rootEffectiveMass");
        In f{data->GetFieldData(), file.string()};
        s.pairStart = f.i32("pairStart");
        s.pairJ = f.i32("pairJ");
        s.wallStart = f.i32("wallStart");
        s.wallContactWall = f.i32("wallContactWall");
        s.wallContactFacet = f.i32("wallContactFacet");
        s.wallContactShear = f.vec("wallContactShear");
        s.wallContactForce = f.vec("wallContactForce");
    }
    {
        const fs::path file = folder / "walls.vtp";
        auto data = readPolyData(file);
        In f{data->GetFieldData(), file.string()};
        const auto kind = f.i32("wallKind"), servo = f.i32("wallServo"), facetWall = f.i32("facetWall");
        const auto names = f.strings("wallName"), materialNames = f.strings("wallMaterialName");
        const auto point = f.vec("wallPoint"), normal = f.vec("wallNormal"), velocity = f.vec("wallVelocity"),
                   axis = f.vec("wallServoAxis"), force = f.vec("wallForce"), moved = f.vec("wallDisplacementSinceBuild"),
                   lastMove = f.vec("wallLastMove"), facets = f.vec("facetVertices");
        const auto kn = f.real("wallNormalStiffness"), ks = f.real("wallShearStiffness"), mu = f.real("wallFriction"),
                   en = f.real("wallNormalRestitution"), es = f.real("wallShearRestitution"),
                   target = f.real("wallServoTarget"), gain = f.real("wallServoGain"), maxSpeed = f.real("wallServoMaxSpeed");
        const std::size_t count = kind.size();
        for (std::size_t size : {servo.size(), names.size(), materialNames.size(), point.size(), normal.size(),
                                 velocity.size(), axis.size(), force.size(), moved.size(), lastMove.size(), kn.size(),
                                 ks.size(), mu.size(), en.size(), es.size(), target.size(), gain.size(), maxSpeed.size()})
            if (size != count) throw InputError("state file '" + file.string() + "': wall table is incomplete");
        if (facets.size() != 3 * facetWall.size())
            throw InputError("state file '" + file.string() + "': facet table is incomplete");
        for (std::size_t w = 0; w < count; ++w) {
            core::Wall wall;
            wall.kind = static_cast<core::WallKind>(kind[w]);
            wall.name = names[w];
            wall.point = point[w];
            wall.normal = normal[w];
            wall.material = core::WallMaterial{materialNames[w], kn[w], ks[w], mu[w], en[w], es[w]};
            wall.velocity = velocity[w];
            wall.servo = servo[w] != 0;
            wall.servoAxis = axis[w];
            wall.servoTargetForce = target[w];
            wall.servoGain = gain[w];
            wall.servoMaxSpeed = maxSpeed[w];
            wall.force = force[w];
            wall.displacementSinceBuild = moved[w];
            wall.lastMove = lastMove[w];
            for (std::size_t k = 0; k < facetWall.size(); ++k)
                if (facetWall[k] == static_cast<std::int32_t>(w))
                    wall.facets.push_back({facets[3 * k], facets[3 * k + 1], facets[3 * k + 2]});
            s.walls.push_back(wall);
        }
    }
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
    Out p{data->GetPointData()};
    p.real("radius", set.radius);
    for (const auto& [name, values] : set.scalars) p.real(name, values);
    for (const auto& [name, values] : set.vectors) p.vec(name, values);
    Out f{data->GetFieldData()};
    for (const auto& [name, values] : set.fieldNumbers) f.real(name, values);
    writePolyData(file, data);
}

PointSet readPoints(const fs::path& file) {
    auto data = readPolyData(file);
    PointSet set;
    set.position = pointsOf(data);
    vtkPointData* pd = data->GetPointData();
    In p{pd, file.string()};
    for (int a = 0; a < pd->GetNumberOfArrays(); ++a) {
        const std::string name = pd->GetArrayName(a);
        const int components = pd->GetArray(a)->GetNumberOfComponents();
        if (name == "radius") set.radius = p.real(name);
        else if (components == 1) set.scalars[name] = p.real(name);
        else if (components == 3) set.vectors[name] = p.vec(name);
    }
    vtkFieldData* fd = data->GetFieldData();
    In f{fd, file.string()};
    for (int a = 0; a < fd->GetNumberOfArrays(); ++a)
        if (fd->GetArray(a) && fd->GetArray(a)->GetNumberOfComponents() == 1)
            set.fieldNumbers[fd->GetArrayName(a)] = f.real(fd->GetArrayName(a));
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
        Out c{data->GetCellData()};
        c.real(cellArrayName, cellValues);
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
