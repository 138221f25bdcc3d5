#include "bdem/ballast/Sleeper.h"

#include "bdem/base/Error.h"
#include "bdem/core/State.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace bdem::ballast {

geometry::Solid sleeperSolid(const SleeperProfile& p, const std::string& where) {
    const double half = 0.5 * p.length;
    const double taperEnd = p.railSeat - p.fastenerOffset; // the rail seat part starts at the inner fastener
    if (!(p.railSeat + p.fastenerOffset < half))
        throw InputError(where + ": the outer fastener (railSeat + fastenerOffset = " +
                         formatNumber(p.railSeat + p.fastenerOffset) + " m) must lie inside the sleeper end (length/2 = " +
                         formatNumber(half) + " m)");
    if (!(0.5 * p.centreLength < taperEnd))
        throw InputError(where + ": centreLength/2 = " + formatNumber(0.5 * p.centreLength) +
                         " m must be less than railSeat - fastenerOffset = " + formatNumber(taperEnd) +
                         " m (the centre part ends before the rail seat part begins)");
    if (!(p.topWidth <= p.baseWidth))
        throw InputError(where + ": topWidth " + formatNumber(p.topWidth) + " m is wider than baseWidth " +
                         formatNumber(p.baseWidth) + " m; allowed: topWidth <= baseWidth");
    const double c = 0.5 * p.centreLength;
    std::vector<geometry::ProfileStation> stations = {
        {-half, p.baseWidth, p.topWidth, p.railSeatHeight}, {-taperEnd, p.baseWidth, p.topWidth, p.railSeatHeight},
        {-c, p.baseWidth, p.topWidth, p.centreHeight},      {c, p.baseWidth, p.topWidth, p.centreHeight},
        {taperEnd, p.baseWidth, p.topWidth, p.railSeatHeight}, {half, p.baseWidth, p.topWidth, p.railSeatHeight}};
    return geometry::profileSolid(stations, where);
}

std::vector<Vec3> fastenerPoints(const SleeperProfile& p) {
    std::vector<Vec3> points;
    for (double seat : {-p.railSeat, p.railSeat})
        for (double side : {-1.0, 1.0}) points.emplace_back(seat + side * p.fastenerOffset, 0.0, p.railSeatHeight);
    return points;
}

std::vector<Vec3> sleeperSphereCentres(const geometry::Solid& solid, double radius, double spacing, bool noneOnTheCentreline,
                                       bool noneOnTheMidPlane) {
    const Vec3 lo = solid.lower(), hi = solid.upper();
    const double step = 2.0 * radius * spacing;
    // x and y: stretched slightly so the outermost spheres touch the extremes; z: from the base up
    auto axis = [&](double a, double b, bool even) {
        const double span = b - a - 2.0 * radius;
        std::vector<double> at;
        if (span < 0) return at;
        int n = static_cast<int>(std::floor(span / step + 1e-9)) + 1;
        if (even && n % 2 == 1) ++n;
        for (int k = 0; k < n; ++k) at.push_back(n == 1 ? 0.5 * (a + b) : a + radius + span * k / (n - 1));
        return at;
    };
    const std::vector<double> xs = axis(lo.x(), hi.x(), noneOnTheCentreline), ys = axis(lo.y(), hi.y(), noneOnTheMidPlane);
    std::vector<Vec3> centres;
    for (double z = lo.z() + radius; z <= hi.z() - radius + 1e-12; z += step)
        for (double y : ys)
            for (double x : xs) {
                const Vec3 c(x, y, z);
                if (solid.contains(c) && solid.distanceToSurface(c) >= radius * (1.0 - 1e-9)) centres.push_back(c);
            }
    return centres;
}

Vec3 SleeperRecord::current(const Vec3& p, const Vec3& centroid, const core::Quat& q) const {
    return centroid + q * (orientationAtCreation.conjugate() * (p - centroidAtCreation));
}

geometry::Solid SleeperRecord::solid(const core::State& state) const {
    return solidAt(state.clumpPosition[clump], state.clumpOrientation[clump]);
}

geometry::Solid SleeperRecord::solidAt(const Vec3& centroid, const core::Quat& orientation) const {
    std::vector<Vec3> moved;
    for (const Vec3& v : vertices) moved.push_back(current(v, centroid, orientation));
    return geometry::Solid(std::move(moved), triangles, "sleeper");
}

std::vector<Vec3> SleeperRecord::currentFasteners(const core::State& state) const {
    std::vector<Vec3> out;
    for (const Vec3& f : fasteners) out.push_back(current(f, state.clumpPosition[clump], state.clumpOrientation[clump]));
    return out;
}

double SleeperRecord::baseLevel(const core::State& state) const {
    double low = INFINITY;
    for (const Vec3& v : vertices)
        low = std::min(low, current(v, state.clumpPosition[clump], state.clumpOrientation[clump]).z());
    return low;
}

double SleeperRecord::fastestPointSpeed(const Vec3& centroid, const core::Quat& orientation, const Vec3& velocity,
                                        const Vec3& spin) const {
    double fastest = 0;
    for (const Vec3& v : vertices) fastest = std::max(fastest, (velocity + spin.cross(current(v, centroid, orientation) - centroid)).norm());
    return fastest;
}

namespace {
std::vector<double> flatten(const std::vector<Vec3>& points) {
    std::vector<double> out;
    for (const Vec3& p : points) out.insert(out.end(), {p.x(), p.y(), p.z()});
    return out;
}
std::vector<Vec3> unflatten(const std::vector<double>& values) {
    std::vector<Vec3> out;
    for (std::size_t k = 0; k + 2 < values.size(); k += 3) out.emplace_back(values[k], values[k + 1], values[k + 2]);
    return out;
}
} // namespace

void storeSleeper(const SleeperRecord& r, std::map<std::string, std::vector<double>>& numbers) {
    numbers["sleeper"] = {static_cast<double>(r.clump),
                          r.sphereRadius,
                          r.designLevel,
                          r.centroidAtCreation.x(),
                          r.centroidAtCreation.y(),
                          r.centroidAtCreation.z(),
                          r.orientationAtCreation.w(),
                          r.orientationAtCreation.x(),
                          r.orientationAtCreation.y(),
                          r.orientationAtCreation.z()};
    numbers["sleeperVertices"] = flatten(r.vertices);
    std::vector<double> triangles;
    for (const auto& t : r.triangles) triangles.insert(triangles.end(), {double(t[0]), double(t[1]), double(t[2])});
    numbers["sleeperTriangles"] = triangles;
    numbers["sleeperFasteners"] = flatten(r.fasteners);
}

std::pair<core::State, SleeperRecord> wholeScene(const core::State& model, const SleeperRecord& sleeper) {
    return unfoldScene(model, sleeper, 63u);
}

std::pair<core::State, SleeperRecord> unfoldScene(const core::State& model, const SleeperRecord& sleeper, unsigned planes) {
    const core::Settings& settings = model.settings;
    const unsigned unfold = planes & static_cast<unsigned>(settings.mirrorPlanes);
    if (unfold == 0) return {model, sleeper};
    // the planes the tools make: the centreline x = 0 (bit 0) and the mirror ends, a pair on y (bits 1, 4)
    const int present = settings.mirrorPlanes;
    const bool tools = (present & ~(1 | 2 | 16)) == 0 && (!(present & 1) || settings.mirrorLower.x() == 0.0) &&
                       ((present & 2) != 0) == ((present & 16) != 0);
    if (!tools)
        throw InputError("the stage is mirrored at planes other than the centreline x = 0 and the mirror ends "
                         "(section.ends = mirror), which the tools do not make");
    std::pair<core::State, SleeperRecord> out{core::unfoldMirrorPlanes(model, unfold), sleeper};
    const core::State& whole = out.first;
    SleeperRecord& record = out.second;
    // the identity copy keeps every position: the whole sleeper is the clump of the part's first member
    const Vec3 first = model.position[static_cast<std::size_t>(model.clumpBegin[sleeper.clump])];
    record.clump = -1;
    for (std::size_t s = 0; s < whole.radius.size() && record.clump < 0; ++s)
        if (whole.clump[s] >= 0 && whole.position[s] == first) record.clump = whole.clump[s];
    if (record.clump < 0) throw std::logic_error("unfoldScene: the sleeper was lost on mirroring");
    // the fasteners of the parts joined; one on a plane (a rail seat at the sleeper's mid-plane) is its own image
    const std::vector<unsigned> joined = core::mirrorSubsets(model.clumpMirrorCut[sleeper.clump] & unfold);
    for (auto m = joined.begin() + 1; m != joined.end(); ++m)
        for (const Vec3& f : sleeper.fasteners) {
            const Vec3 image = core::MirrorImage(settings, *m).point(f);
            const bool known = std::any_of(record.fasteners.begin(), record.fasteners.end(),
                                           [&](const Vec3& g) { return (g - image).norm() <= 1e-12 * (1.0 + image.norm()); });
            if (!known) record.fasteners.push_back(image);
        }
    // the joined body's frame differs from the part's by a fixed turn B (q_whole = q_part B); taking B
    // into the frame at creation keeps current() the same map
    const core::Quat turn = model.clumpOrientation[sleeper.clump].conjugate() * whole.clumpOrientation[record.clump];
    record.orientationAtCreation = (sleeper.orientationAtCreation * turn).normalized();
    return out;
}

SleeperRecord loadSleeper(const std::map<std::string, std::vector<double>>& numbers, const std::string& where) {
    const auto it = numbers.find("sleeper");
    if (it == numbers.end() || it->second.size() != 10 || !numbers.count("sleeperVertices") ||
        !numbers.count("sleeperTriangles") || !numbers.count("sleeperFasteners"))
        throw InputError(where + ": the stage holds no sleeper; run placeSleeper first (or give -from a stage made "
                                 "after it)");
    const std::vector<double>& s = it->second;
    SleeperRecord r;
    r.clump = static_cast<int>(s[0]);
    r.sphereRadius = s[1];
    r.designLevel = s[2];
    r.centroidAtCreation = Vec3(s[3], s[4], s[5]);
    r.orientationAtCreation = core::Quat(s[6], s[7], s[8], s[9]);
    r.vertices = unflatten(numbers.at("sleeperVertices"));
    const std::vector<double>& t = numbers.at("sleeperTriangles");
    for (std::size_t k = 0; k + 2 < t.size(); k += 3)
        r.triangles.push_back({static_cast<int>(t[k]), static_cast<int>(t[k + 1]), static_cast<int>(t[k + 2])});
    r.fasteners = unflatten(numbers.at("sleeperFasteners"));
    return r;
}

const char* faceName(SleeperFace face) {
    switch (face) {
    case SleeperFace::Base: return "base";
    case SleeperFace::Crib: return "crib";
    case SleeperFace::Shoulder: return "shoulder";
    case SleeperFace::Top: return "top";
    }
    return "?";
}

std::vector<SleeperContact> sleeperContacts(const core::Simulation& sim, const SleeperRecord& record) {
    const geometry::Solid solid = record.solidAt(sim.clumpPosition(record.clump), sim.clumpOrientation(record.clump));
    auto faceAt = [&](const Vec3& point) {
        const Vec3 n = solid.nearestFacetNormal(point);
        if (n.z() < -0.7) return SleeperFace::Base;
        if (n.z() > 0.7) return SleeperFace::Top;
        if (std::abs(n.x()) > std::abs(n.y())) return SleeperFace::Shoulder;
        return SleeperFace::Crib;
    };
    // the contact point of spheres i at a and j at b
    auto pointBetween = [&](int i, int j, const Vec3& a, const Vec3& b) {
        const Vec3 d = b - a;
        const double dist = d.norm();
        const double overlap = sim.radii()[i] + sim.radii()[j] - dist;
        return Vec3(a + (sim.radii()[i] - 0.5 * overlap) * d / dist);
    };
    std::vector<SleeperContact> out;
    for (const auto& [i, j] : sim.candidatePairs()) {
        const bool iSleeper = sim.sphereClump(i) == record.clump, jSleeper = sim.sphereClump(j) == record.clump;
        if (iSleeper == jSleeper) continue;
        const int sleeperSphere = iSleeper ? i : j, other = iSleeper ? j : i;
        const Vec3 force = sim.pairForce(sleeperSphere, other);
        if (force.squaredNorm() == 0) continue;
        const Vec3 point = pointBetween(sleeperSphere, other, sim.positions()[sleeperSphere], sim.positions()[other]);
        out.push_back({point, force, faceAt(point), other});
    }
    if (!sim.settings().mirrored()) return out;
    // A mirrored model: its sleeper part also touches the images of ballast spheres (and a ballast sphere
    // touches the image of the part), and the other parts of the sleeper have the images of every contact.
    // So the list is the whole sleeper's, as the full scene has it.
    for (const core::Simulation::ImageContact& c : sim.imageContacts()) {
        const bool iSleeper = sim.sphereClump(c.i) == record.clump, jSleeper = sim.sphereClump(c.j) == record.clump;
        if (iSleeper == jSleeper) continue;
        const Vec3 atI = pointBetween(c.i, c.j, sim.positions()[c.i], c.image.point(sim.positions()[c.j]));
        // with j the sleeper's, the contact as j itself has it: the mirror of its image's
        const Vec3 point = iSleeper ? atI : c.image.point(atI);
        const Vec3 force = iSleeper ? c.force : Vec3(-c.image.vector(c.force));
        out.push_back({point, force, faceAt(point), iSleeper ? c.j : c.i});
    }
    const std::size_t modelled = out.size();
    const std::vector<unsigned> parts = core::mirrorSubsets(sim.clumpMirrorCut(record.clump));
    for (auto m = parts.begin() + 1; m != parts.end(); ++m) {
        const core::MirrorImage image(sim.settings(), *m);
        for (std::size_t k = 0; k < modelled; ++k) {
            SleeperContact mirrored = out[k];
            mirrored.point = image.point(mirrored.point);
            mirrored.force = image.vector(mirrored.force);
            mirrored.face = faceAt(mirrored.point);
            out.push_back(mirrored);
        }
    }
    return out;
}

BaseSupport baseSupport(const std::vector<SleeperContact>& contacts, double xMin, double xMax, double bin) {
    BaseSupport s;
    const int n = std::max(1, static_cast<int>(std::round((xMax - xMin) / bin)));
    const double width = (xMax - xMin) / n;
    for (int k = 0; k < n; ++k) s.bins.push_back({xMin + k * width, xMin + (k + 1) * width, 0, 0.0});
    for (const SleeperContact& c : contacts) {
        if (c.face != SleeperFace::Base) continue;
        const int k = std::clamp(static_cast<int>((c.point.x() - xMin) / width), 0, n - 1);
        ++s.bins[k].contacts;
        s.bins[k].verticalForce += c.force.z();
    }
    int covered = 0;
    for (const SupportBin& b : s.bins) {
        if (b.contacts > 0) ++covered;
        else s.unsupportedLength += width;
    }
    s.coverage = static_cast<double>(covered) / n;
    return s;
}

} // namespace bdem::ballast
