#include "bdem/ballast/Sleeper.h"

#include "bdem/base/Error.h"
#include "bdem/core/State.h"

#include <algorithm>
#include <cmath>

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

std::vector<Vec3> sleeperSphereCentres(const geometry::Solid& solid, double radius, double spacing) {
    const Vec3 lo = solid.lower(), hi = solid.upper();
    const double step = 2.0 * radius * spacing;
    // x and y: stretched slightly so the outermost spheres touch the extremes; z: from the base up
    auto axis = [&](double a, double b) {
        const double span = b - a - 2.0 * radius;
        std::vector<double> at;
        if (span < 0) return at;
        const int n = static_cast<int>(std::floor(span / step + 1e-9)) + 1;
        for (int k = 0; k < n; ++k) at.push_back(n == 1 ? 0.5 * (a + b) : a + radius + span * k / (n - 1));
        return at;
    };
    const std::vector<double> xs = axis(lo.x(), hi.x()), ys = axis(lo.y(), hi.y());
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
    std::vector<SleeperContact> out;
    for (const auto& [i, j] : sim.candidatePairs()) {
        const bool iSleeper = sim.sphereClump(i) == record.clump, jSleeper = sim.sphereClump(j) == record.clump;
        if (iSleeper == jSleeper) continue;
        const int sleeperSphere = iSleeper ? i : j, other = iSleeper ? j : i;
        const Vec3 force = sim.pairForce(sleeperSphere, other);
        if (force.squaredNorm() == 0) continue;
        const Vec3& a = sim.positions()[sleeperSphere];
        const Vec3& b = sim.positions()[other];
        const Vec3 d = b - a;
        const double dist = d.norm();
        const double overlap = sim.radii()[sleeperSphere] + sim.radii()[other] - dist;
        const Vec3 point = a + (sim.radii()[sleeperSphere] - 0.5 * overlap) * d / dist;
        const Vec3 n = solid.nearestFacetNormal(point);
        SleeperFace face;
        if (n.z() < -0.7) face = SleeperFace::Base;
        else if (n.z() > 0.7) face = SleeperFace::Top;
        else if (std::abs(n.x()) > std::abs(n.y())) face = SleeperFace::Shoulder;
        else face = SleeperFace::Crib;
        out.push_back({point, force, face, other});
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
