// The full scene a model bounded by mirror planes stands for: every sphere, clump, bond, break, contact
// and wall copied through each combination of the planes, the parts of a clump that the planes cut put
// back together into one body, and two planes on one axis turned into the periodic axis they stand for.
#include "bdem/core/State.h"

#include "bdem/base/Error.h"
#include "bdem/core/MassProperties.h"

#include <algorithm>
#include <array>
#include <bit>
#include <stdexcept>
#include <tuple>

namespace bdem::core {

namespace {

/// Replaces the rows of one structure-of-arrays table by the rows `source` of the same table.
struct GatherRows {
    Table table;
    std::size_t rows;
    const std::vector<std::int32_t>& source;
    template <class T>
    void operator()(Column<T> column) const {
        if (column.info.table != table || column.values.size() != rows) return; // an empty optional column
        std::vector<T> out;
        out.reserve(source.size());
        for (std::int32_t s : source) out.push_back(column.values[static_cast<std::size_t>(s)]);
        column.values = std::move(out);
    }
    template <class Row, class T>
    void operator()(const Field<Row, T>&) const {}
    template <class T>
    void operator()(const Value<T>&) const {}
};

struct FullPair {
    std::int32_t a, b;
    Vec3 shear, force, torqueOnB;
    std::int32_t bond, touching;
};

/// A pair of a sphere and the image of another through planes that stay mirror planes.
struct KeptMirrorPair {
    std::int32_t i, j;
    std::uint8_t image;
    Vec3 shear, force;
    std::int32_t touching;
};

} // namespace

State mirroredToFull(const State& half) { return unfoldMirrorPlanes(half, 63u); }

State unfoldMirrorPlanes(const State& half, unsigned planes) {
    const Settings& settings = half.settings;
    const unsigned unfold = planes & static_cast<unsigned>(settings.mirrorPlanes);
    if (unfold == 0) return half;
    for (int axis = 0; axis < 3; ++axis) {
        const unsigned pair = (1u << axis) | (1u << (axis + 3));
        if ((static_cast<unsigned>(settings.mirrorPlanes) & pair) == pair && (unfold & pair) != 0 && (unfold & pair) != pair)
            throw InputError(std::string("mirror planes: the two on axis ") + "xyz"[axis] +
                             " stand for one periodic axis; unfold both of them or neither");
    }
    validateState(half, "mirrored model");

    // One generating plane per unfolded axis. Two planes on one axis stand for a period of twice their
    // distance: the copy through the lower plane fills it, and the axis becomes periodic.
    Settings full = settings;
    full.mirrorPlanes = settings.mirrorPlanes & static_cast<int>(~unfold);
    unsigned generating = 0, periodicUpper = 0;
    for (int axis = 0; axis < 3; ++axis) {
        const bool lower = unfold & (1u << axis), upper = unfold & (1u << (axis + 3));
        if (lower && upper) {
            if (full.periodic())
                throw InputError("mirror planes: two on axis " + std::string(1, "xyz"[axis]) +
                                 " stand for a periodic axis, and the scene has one already (the engine holds one)");
            full.periodicAxis = axis;
            full.periodicOrigin = 2.0 * settings.mirrorLower[axis] - settings.mirrorUpper[axis];
            full.periodicLength = 2.0 * (settings.mirrorUpper[axis] - settings.mirrorLower[axis]);
            full.domainMin[axis] = -INFINITY;
            full.domainMax[axis] = INFINITY;
            generating |= 1u << axis;
            periodicUpper |= 1u << (axis + 3);
        } else if (lower) {
            generating |= 1u << axis;
            full.domainMin[axis] = 2.0 * settings.mirrorLower[axis] - settings.domainMax[axis];
        } else if (upper) {
            generating |= 1u << (axis + 3);
            full.domainMax[axis] = 2.0 * settings.mirrorUpper[axis] - settings.domainMin[axis];
        }
    }
    // the image through an upper plane of a periodic pair is the one through its lower plane, a period on
    auto generatingMask = [&](unsigned mask) {
        for (int axis = 0; axis < 3; ++axis)
            if (mask & periodicUpper & (1u << (axis + 3))) mask = (mask & ~(1u << (axis + 3))) | (1u << axis);
        return mask;
    };
    const std::vector<unsigned> copies = mirrorSubsets(generating);
    std::array<int, 64> copyIndex{};
    copyIndex.fill(-1);
    for (std::size_t k = 0; k < copies.size(); ++k) copyIndex[copies[k]] = static_cast<int>(k);

    const std::size_t n = half.radius.size(), clumps = half.clumpMass.size();
    // the planes that stay cut a clump's copies as they cut the clump; only the unfolded ones join parts
    const auto unfoldedCut = [&](std::size_t c) { return half.clumpMirrorCut[c] & unfold; };
    for (std::size_t c = 0; c < clumps; ++c)
        if (unfoldedCut(c) & ~generating)
            throw InputError("mirror planes: clump " + std::to_string(c) +
                             " is cut by the upper plane of a pair on one axis; only a lower plane of such a pair may cut a body");

    // spheres copy by copy; the parts of a cut clump go together where its first part is
    std::vector<std::int32_t> sphereSource, clumpSource;
    std::vector<unsigned> sphereCopy, clumpCopy;
    std::vector<std::vector<std::int32_t>> fullSphere(64), fullClump(64);
    for (unsigned m : copies) {
        fullSphere[m].assign(n, -1);
        fullClump[m].assign(clumps, -1);
    }
    for (unsigned m : copies)
        for (std::size_t s = 0; s < n; ++s) {
            const int c = half.clump[s];
            const unsigned cut = c >= 0 ? unfoldedCut(static_cast<std::size_t>(c)) : 0u;
            if (c >= 0 && static_cast<std::int32_t>(s) == half.clumpBegin[c] && (m & cut) == 0) {
                for (unsigned u : mirrorSubsets(cut)) fullClump[m | u][c] = static_cast<std::int32_t>(clumpSource.size());
                clumpSource.push_back(c);
                clumpCopy.push_back(m);
            }
            if (cut == 0) {
                fullSphere[m][s] = static_cast<std::int32_t>(sphereSource.size());
                sphereSource.push_back(static_cast<std::int32_t>(s));
                sphereCopy.push_back(m);
                continue;
            }
            if ((m & cut) != 0 || static_cast<std::int32_t>(s) != half.clumpBegin[c]) continue;
            for (unsigned u : mirrorSubsets(cut))
                for (std::int32_t k = half.clumpBegin[c]; k < half.clumpEnd[c]; ++k) {
                    fullSphere[m | u][k] = static_cast<std::int32_t>(sphereSource.size());
                    sphereSource.push_back(k);
                    sphereCopy.push_back(m | u);
                }
        }

    State out = half;
    forEachColumn(out, GatherRows{Table::Spheres, n, sphereSource});
    forEachColumn(out, GatherRows{Table::Clumps, clumps, clumpSource});
    std::int32_t groupStride = 1;
    for (std::int32_t g : half.group) groupStride = std::max(groupStride, g + 1);

    for (std::size_t k = 0; k < sphereSource.size(); ++k) {
        const MirrorImage image(settings, sphereCopy[k]);
        const std::int32_t s = sphereSource[k];
        out.position[k] = image.point(half.position[s]);
        out.positionAtBuild[k] = image.point(half.positionAtBuild[s]);
        out.velocity[k] = image.vector(half.velocity[s]);
        out.spin[k] = image.pseudoVector(half.spin[s]);
        out.force[k] = image.vector(half.force[s]);
        out.torque[k] = image.pseudoVector(half.torque[s]);
        const int c = half.clump[s];
        if (c >= 0) out.clump[k] = fullClump[sphereCopy[k]][c];
        const bool wholeBodyPart = c >= 0 && unfoldedCut(static_cast<std::size_t>(c)) != 0;
        if (half.group[s] >= 0 && !wholeBodyPart) out.group[k] = half.group[s] + copyIndex[sphereCopy[k]] * groupStride;
    }

    for (std::size_t q = 0; q < clumpSource.size(); ++q) {
        const std::int32_t c = clumpSource[q];
        const unsigned m = clumpCopy[q], cut = unfoldedCut(static_cast<std::size_t>(c));
        const MirrorImage image(settings, m);
        const std::vector<unsigned> parts = mirrorSubsets(cut);
        out.clumpBegin[q] = fullSphere[m][half.clumpBegin[c]];
        out.clumpEnd[q] = fullSphere[m | cut][half.clumpEnd[c] - 1] + 1;
        out.clumpMirrorCut[q] = static_cast<std::uint8_t>(half.clumpMirrorCut[c] & ~unfold);
        const Mat3 rotation = half.clumpOrientation[c].toRotationMatrix();
        Vec3 force = Vec3::Zero(), torque = Vec3::Zero(), load = Vec3::Zero(), loadTorque = Vec3::Zero();
        for (unsigned u : parts) {
            const MirrorImage part(settings, m | u);
            force += part.vector(half.clumpForce[c]);
            torque += part.pseudoVector(half.clumpTorque[c]);
            load += part.vector(half.clumpExternalForce[c]);
            loadTorque += part.pseudoVector(half.clumpExternalTorque[c]);
        }
        out.clumpForce[q] = force;
        out.clumpTorque[q] = torque;
        out.clumpExternalForce[q] = load;
        out.clumpExternalTorque[q] = loadTorque;
        out.clumpVelocity[q] = image.vector(half.clumpVelocity[c]);
        out.clumpSpin[q] = image.pseudoVector(half.clumpSpin[c]);
        if (cut == 0) {
            // A reflected body: R Q is improper, so the body frame takes a reflection S = diag(1, 1, -1)
            // too (R Q S is a rotation; S keeps the principal axes, and member offsets become S offset).
            out.clumpPosition[q] = image.point(half.clumpPosition[c]);
            out.clumpAngularMomentum[q] = image.pseudoVector(half.clumpAngularMomentum[c]);
            Mat3 turned = image.sign.asDiagonal() * rotation;
            if (image.det < 0) {
                turned.col(2) = -turned.col(2);
                for (std::int32_t k = out.clumpBegin[q]; k < out.clumpEnd[q]; ++k) out.memberOffset[k].z() *= -1.0;
            }
            out.clumpOrientation[q] = Quat(turned).normalized();
            continue;
        }
        // The parts of a body the planes cut: one body again, with the mass, centroid and inertia of all.
        const double partMass = half.clumpMass[c];
        const Mat3 partInertia = rotation * half.clumpInertia[c].asDiagonal() * rotation.transpose();
        Vec3 centroid = Vec3::Zero();
        for (unsigned u : parts) centroid += MirrorImage(settings, m | u).point(half.clumpPosition[c]);
        centroid /= static_cast<double>(parts.size());
        Mat3 inertia = Mat3::Zero();
        for (unsigned u : parts) {
            const MirrorImage part(settings, m | u);
            const Vec3 d = part.point(half.clumpPosition[c]) - centroid;
            const Mat3 reflect = part.sign.asDiagonal();
            inertia += reflect * partInertia * reflect + partMass * (d.squaredNorm() * Mat3::Identity() - d * d.transpose());
        }
        const PrincipalAxes principal = principalAxes(inertia);
        out.clumpMass[q] = partMass * static_cast<double>(parts.size());
        out.clumpPosition[q] = centroid;
        out.clumpInertia[q] = principal.moments;
        out.clumpOrientation[q] = Quat(principal.axes).normalized();
        out.clumpAngularMomentum[q] = inertia * out.clumpSpin[q];
        out.clumpDampingAcc[q] = half.clumpDampingAcc[c] * static_cast<double>(parts.size());
        out.clumpWorkAcc[q] = half.clumpWorkAcc[c] * static_cast<double>(parts.size());
        for (std::int32_t k = out.clumpBegin[q]; k < out.clumpEnd[q]; ++k)
            out.memberOffset[k] = principal.axes.transpose() * (out.position[k] - centroid);
    }

    // bonds and their failures, copy by copy
    std::vector<std::vector<std::int32_t>> fullBond(64);
    out.bonds.clear();
    out.breaks.clear();
    for (unsigned m : copies) {
        fullBond[m].assign(half.bonds.size(), -1);
        for (std::size_t b = 0; b < half.bonds.size(); ++b) {
            Bond bond = half.bonds[b];
            bond.i = fullSphere[m][half.bonds[b].i];
            bond.j = fullSphere[m][half.bonds[b].j];
            if (bond.i > bond.j) std::swap(bond.i, bond.j);
            fullBond[m][b] = static_cast<std::int32_t>(out.bonds.size());
            out.bonds.push_back(bond);
        }
    }
    for (unsigned m : copies)
        for (const BondBreak& record : half.breaks) {
            BondBreak copy = record;
            copy.position = MirrorImage(settings, m).point(record.position);
            copy.bond = fullBond[m][record.bond];
            copy.sphereI = fullSphere[m][record.sphereI];
            copy.sphereJ = fullSphere[m][record.sphereJ];
            if (record.group >= 0) copy.group = record.group + copyIndex[m] * groupStride;
            out.breaks.push_back(copy);
        }
    std::stable_sort(out.breaks.begin(), out.breaks.end(),
                     [](const BondBreak& a, const BondBreak& b) { return a.step < b.step; });

    // walls: a plane that is its own mirror image stays one wall, which the copies share
    std::vector<std::vector<std::int32_t>> fullWall(64);
    out.walls.clear();
    for (unsigned m : copies) {
        const MirrorImage image(settings, m);
        fullWall[m].assign(half.walls.size(), -1);
        for (std::size_t w = 0; w < half.walls.size(); ++w) {
            Wall wall = half.walls[w];
            wall.point = image.point(wall.point);
            wall.normal = image.vector(wall.normal);
            for (auto& facet : wall.facets)
                for (Vec3& v : facet) v = image.point(v);
            wall.velocity = image.vector(wall.velocity);
            wall.servoAxis = image.vector(wall.servoAxis);
            wall.force = image.vector(wall.force);
            wall.displacementSinceBuild = image.vector(wall.displacementSinceBuild);
            wall.lastMove = image.vector(wall.lastMove);
            std::int32_t same = -1;
            if (wall.kind == WallKind::Plane)
                for (std::size_t o = 0; o < out.walls.size(); ++o) {
                    const Wall& other = out.walls[o];
                    const double scale = 1.0 + other.point.norm();
                    if (other.kind == WallKind::Plane && (other.normal - wall.normal).norm() < 1e-12 &&
                        std::abs(other.normal.dot(other.point - wall.point)) < 1e-12 * scale &&
                        (other.velocity - wall.velocity).norm() <= 1e-12 * (1.0 + wall.velocity.norm()))
                        same = static_cast<std::int32_t>(o);
                }
            if (same >= 0) {
                out.walls[same].force += wall.force;
                fullWall[m][w] = same;
                continue;
            }
            if (m != 0) wall.name += "-mirror" + std::to_string(m);
            fullWall[m][w] = static_cast<std::int32_t>(out.walls.size());
            out.walls.push_back(wall);
        }
    }

    // neighbour tables with their history: the pairs of every copy, and each mirror pair as the pairs
    // of the full scene it stands for (or as mirror pairs again, through the planes that stay)
    for (auto* column : {&out.mirrorI, &out.mirrorJ, &out.mirrorTouching}) column->clear();
    out.mirrorImage.clear();
    out.mirrorShear.clear();
    out.mirrorForce.clear();
    if (half.prepared) {
        std::vector<FullPair> pairs;
        std::vector<KeptMirrorPair> kept;
        for (unsigned m : copies) {
            const MirrorImage image(settings, m);
            for (std::size_t i = 0; i < n; ++i)
                for (std::int32_t p = half.pairStart[i]; p < half.pairStart[i + 1]; ++p) {
                    const std::int32_t bond = half.pairBond[p];
                    pairs.push_back({fullSphere[m][i], fullSphere[m][half.pairJ[p]], image.vector(half.pairShear[p]),
                                     image.vector(half.pairForce[p]), image.pseudoVector(half.pairTorqueJ[p]),
                                     bond >= 0 ? fullBond[m][bond] : -1, half.pairTouching[p]});
                }
        }
        for (std::size_t k = 0; k < half.mirrorI.size(); ++k) {
            const unsigned through = generatingMask(half.mirrorImage[k] & unfold), stays = half.mirrorImage[k] & ~unfold;
            const std::int32_t i = half.mirrorI[k], j = half.mirrorJ[k];
            for (unsigned m : copies) {
                std::int32_t a = fullSphere[m][i], b = fullSphere[m ^ through][j];
                if (i == j && a > b) continue; // a sphere and its own image: one pair, met from both sides
                const MirrorImage image(settings, m);
                Vec3 shear = image.vector(half.mirrorShear[k]), force = image.vector(half.mirrorForce[k]);
                if (stays == 0) {
                    pairs.push_back({a, b, shear, force, Vec3::Zero(), -1, half.mirrorTouching[k]});
                    continue;
                }
                if (a > b) {
                    // the same contact seen from b, reflected through the planes that stay: b meets a's image
                    const MirrorImage back(settings, stays);
                    std::swap(a, b);
                    shear = -back.vector(shear);
                    force = -back.vector(force);
                }
                kept.push_back({a, b, static_cast<std::uint8_t>(stays), shear, force, half.mirrorTouching[k]});
            }
        }
        std::sort(kept.begin(), kept.end(), [](const KeptMirrorPair& x, const KeptMirrorPair& y) {
            return std::tie(x.i, x.j, x.image) < std::tie(y.i, y.j, y.image);
        });
        for (const KeptMirrorPair& pair : kept) {
            out.mirrorI.push_back(pair.i);
            out.mirrorJ.push_back(pair.j);
            out.mirrorImage.push_back(pair.image);
            out.mirrorShear.push_back(pair.shear);
            out.mirrorForce.push_back(pair.force);
            out.mirrorTouching.push_back(pair.touching);
        }
        for (FullPair& pair : pairs)
            if (pair.a > pair.b) {
                // stored on the lower index: the force on the other sphere is the opposite one, and its
                // torque is derived again at the next step
                std::swap(pair.a, pair.b);
                pair.shear = -pair.shear;
                pair.force = -pair.force;
                pair.torqueOnB.setZero();
            }
        std::sort(pairs.begin(), pairs.end(),
                  [](const FullPair& x, const FullPair& y) { return std::tie(x.a, x.b) < std::tie(y.a, y.b); });
        for (std::size_t k = 1; k < pairs.size(); ++k)
            if (pairs[k].a == pairs[k - 1].a && pairs[k].b == pairs[k - 1].b)
                throw std::logic_error("mirroredToFull: pair (" + std::to_string(pairs[k].a) + ", " +
                                       std::to_string(pairs[k].b) + ") twice");
        const std::size_t fullCount = sphereSource.size();
        out.pairStart.assign(fullCount + 1, 0);
        out.pairJ.clear();
        out.pairShear.clear();
        out.pairForce.clear();
        out.pairTorqueJ.clear();
        out.pairBond.clear();
        out.pairTouching.clear();
        out.pairRootEffectiveMass.clear();
        for (const FullPair& pair : pairs) {
            ++out.pairStart[pair.a + 1];
            out.pairJ.push_back(pair.b);
            out.pairShear.push_back(pair.shear);
            out.pairForce.push_back(pair.force);
            out.pairTorqueJ.push_back(pair.torqueOnB);
            out.pairBond.push_back(pair.bond);
            out.pairTouching.push_back(pair.touching);
            const double ma = out.mass[pair.a], mb = out.mass[pair.b];
            out.pairRootEffectiveMass.push_back(std::sqrt(ma * mb / (ma + mb)));
        }
        for (std::size_t s = 0; s < fullCount; ++s) out.pairStart[s + 1] += out.pairStart[s];

        // wall contacts: sphere by sphere, sorted by wall and facet as the rows are
        out.wallStart.assign(1, 0);
        out.wallContactWall.clear();
        out.wallContactFacet.clear();
        out.wallContactShear.clear();
        out.wallContactForce.clear();
        for (std::size_t k = 0; k < fullCount; ++k) {
            const std::int32_t s = sphereSource[k];
            const unsigned m = sphereCopy[k];
            const MirrorImage image(settings, m);
            std::vector<std::tuple<std::int32_t, std::int32_t, Vec3, Vec3>> row;
            for (std::int32_t c = half.wallStart[s]; c < half.wallStart[s + 1]; ++c)
                row.emplace_back(fullWall[m][half.wallContactWall[c]], half.wallContactFacet[c],
                                 image.vector(half.wallContactShear[c]), image.vector(half.wallContactForce[c]));
            std::sort(row.begin(), row.end(), [](const auto& x, const auto& y) {
                return std::tie(std::get<0>(x), std::get<1>(x)) < std::tie(std::get<0>(y), std::get<1>(y));
            });
            for (const auto& [wall, facet, shear, force] : row) {
                out.wallContactWall.push_back(wall);
                out.wallContactFacet.push_back(facet);
                out.wallContactShear.push_back(shear);
                out.wallContactForce.push_back(force);
            }
            out.wallStart.push_back(static_cast<std::int32_t>(out.wallContactWall.size()));
        }
    }
    out.settings = full;
    // the ledger starts afresh in the full scene (what the model exchanged is half of it, or a quarter)
    clearLedger(out);
    validateState(out, full.mirrored() ? "model unfolded at some of its mirror planes" : "full scene from the mirrored model");
    return out;
}

} // namespace bdem::core
