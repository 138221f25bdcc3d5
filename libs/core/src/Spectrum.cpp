// The largest eigenfrequency of the current contact network, by power iteration on M^-1 K: the step at
// which the central-difference scheme really goes unstable, where criticalTimeStep() gives a bound that
// sums over every neighbour candidate. See doc/engine.md, "Time step".
#include "Geometry.h"
#include "bdem/core/Simulation.h"

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstdint>

namespace bdem::core {

namespace {
/// One body's generalised displacement: translation and small rotation.
struct Motion {
    Vec3 u = Vec3::Zero(), theta = Vec3::Zero();
};

/// A start vector that is the same on every machine and thread count, with some of every mode in it.
double startComponent(std::uint64_t k) {
    k = (k + 0x9e3779b97f4a7c15ull) * 0xbf58476d1ce4e5b9ull;
    k ^= k >> 31;
    k *= 0x94d049bb133111ebull;
    k ^= k >> 29;
    return static_cast<double>(k >> 11) * (1.0 / 9007199254740992.0) - 0.5;
}
} // namespace

SpectralStep Simulation::spectralTimeStep(int maxIterations, double tolerance) {
    ensureReady();
    const std::size_t n = st_.radius.size();
    const std::size_t clumps = st_.clumpMass.size();
    const std::size_t bodies = n + clumps; // free spheres by index, clump c at n + c; members are unused
    const std::size_t materialCount = st_.materials.size();
    auto bodyOf = [&](std::size_t s) { return st_.clump[s] >= 0 ? n + static_cast<std::size_t>(st_.clump[s]) : s; };

    // which components move: a prescribed component has no mode, and a clump member is its clump
    std::vector<std::uint8_t> fixed(bodies, FixAll);
    for (std::size_t s = 0; s < n; ++s)
        if (st_.clump[s] < 0) fixed[s] = st_.dofs[s];
    for (std::size_t c = 0; c < clumps; ++c) fixed[n + c] = st_.clumpDofs[c];
    auto mask = [&](std::size_t b, Motion& m) {
        for (int k = 0; k < 3; ++k)
            if (fixed[b] & (1u << k)) m.u[k] = 0;
        if (fixed[b] & FixRotation) m.theta.setZero();
        if (b < n) return;
        // a clump cut by mirror planes moves only as its symmetric body can, and held axes do not turn
        // (see integrateClumps)
        const unsigned cut = st_.clumpMirrorCut[b - n], axes = (cut | (cut >> 3)) & 7u;
        for (int k = 0; k < 3; ++k)
            if (axes & (1u << k)) m.u[k] = 0;
        const unsigned spin = clumpFreeRotationAxes(b - n);
        if (spin == 7u) return;
        const double keep = std::popcount(spin) == 1 ? m.theta[std::countr_zero(spin)] : 0.0;
        m.theta.setZero();
        if (keep != 0) m.theta[std::countr_zero(spin)] = keep;
    };
    std::vector<Mat3> clumpInverseInertia(clumps), clumpInertia(clumps);
    for (std::size_t c = 0; c < clumps; ++c) {
        const Mat3 rotation = st_.clumpOrientation[c].toRotationMatrix();
        const double scale = clumpScale(c);
        clumpInertia[c] = rotation * (scale * st_.clumpInertia[c]).asDiagonal() * rotation.transpose();
        clumpInverseInertia[c] = rotation * (scale * st_.clumpInertia[c]).cwiseInverse().asDiagonal() * rotation.transpose();
    }
    // M x and M^-1 x; a sphere's mass and inertia are the (possibly density-scaled) ones the step uses
    auto applyMass = [&](std::size_t b, const Motion& x, bool inverse) {
        Motion out;
        if (fixed[b] == FixAll) return out; // no mode (and a clump member's own mass is not its clump's)
        if (b < n) {
            const double m = 1.0 / st_.inverseMass[b], inertia = 1.0 / st_.inverseInertia[b];
            out.u = inverse ? Vec3(x.u / m) : Vec3(x.u * m);
            out.theta = inverse ? Vec3(x.theta / inertia) : Vec3(x.theta * inertia);
        } else {
            const std::size_t c = b - n;
            const double m = clumpScale(c) * st_.clumpMass[c];
            out.u = inverse ? Vec3(x.u / m) : Vec3(x.u * m);
            out.theta = (inverse ? clumpInverseInertia[c] : clumpInertia[c]) * x.theta;
        }
        return out;
    };
    // where a contact acts on body b, from the centre of that body
    auto arm = [&](std::size_t s, const Vec3& fromSphereCentre) {
        const int c = st_.clump[s];
        return c < 0 ? fromSphereCentre : Vec3(st_.position[s] + fromSphereCentre - st_.clumpPosition[c]);
    };

    // the linearised contacts: touching pairs and intact bonds (a bond acts stretched too), touching walls
    struct Spring {
        std::size_t bodyI, bodyJ; // bodyJ == bodies for a wall
        Vec3 normal, armI, armJ;  // armJ: of j's image for a mirror pair
        double kn, ks;
        Vec3 signJ = Vec3::Ones(); // a mirror pair sees j through R = diag(signJ), of determinant detJ
        double detJ = 1;
    };
    std::vector<Spring> springs;
    for (std::size_t i = 0; i < n; ++i) {
        for (int p = st_.pairStart[i]; p < st_.pairStart[i + 1]; ++p) {
            const std::size_t j = static_cast<std::size_t>(st_.pairJ[p]);
            const Vec3 d = pairSeparation(p, st_.position[i], st_.position[j]);
            const double dist = d.norm();
            const double overlap = st_.radius[i] + st_.radius[j] - dist;
            if (!(overlap > 0 || st_.pairBond[p] >= 0) || !(dist > 0)) continue;
            const Vec3 nrm = d / dist;
            const ContactLaw& law = pairLaw_[static_cast<std::size_t>(st_.material[i]) * materialCount + st_.material[j]];
            const double ai = st_.radius[i] - 0.5 * overlap, aj = st_.radius[j] - 0.5 * overlap;
            springs.push_back({bodyOf(i), bodyOf(j), nrm, arm(i, ai * nrm), arm(j, -aj * nrm), law.kn, law.ks});
        }
        for (int k = st_.wallStart[i]; k < st_.wallStart[i + 1]; ++k) {
            const Wall& wall = st_.walls[st_.wallContactWall[k]];
            const Vec3 xWall = wallSidePosition(i, st_.position[i]);
            const detail::WallGeometry g = detail::wallContactGeometry(wall, st_.wallContactFacet[k], xWall);
            if (!(st_.radius[i] - g.distance > 0)) continue;
            if (wall.kind == WallKind::Mesh && meshRowShadow(i, k, xWall) >= 0) continue;
            const ContactLaw& law = wallLaw_[static_cast<std::size_t>(st_.wallContactWall[k]) * materialCount + st_.material[i]];
            springs.push_back({bodyOf(i), bodies, g.normal, arm(i, g.distance * g.normal), Vec3::Zero(), law.kn, law.ks});
        }
    }

    // Mirror pairs: j's image moves by R u_j and turns by det(R) R theta_j, and what it takes goes back
    // to j through R. A sphere and its own image are one spring of which the model holds half: half the
    // stiffness on both of its ends, which are the one body.
    for (std::size_t k = 0; k < st_.mirrorI.size(); ++k) {
        const std::size_t i = static_cast<std::size_t>(st_.mirrorI[k]), j = static_cast<std::size_t>(st_.mirrorJ[k]);
        const MirrorImage image(st_.settings, st_.mirrorImage[k]);
        const Vec3 d = nearestImage(image.point(st_.position[j]) - st_.position[i]);
        const double dist = d.norm();
        const double overlap = st_.radius[i] + st_.radius[j] - dist;
        if (!(overlap > 0) || !(dist > 0)) continue;
        const Vec3 nrm = d / dist;
        const ContactLaw& law = pairLaw_[static_cast<std::size_t>(st_.material[i]) * materialCount + st_.material[j]];
        const double ai = st_.radius[i] - 0.5 * overlap, aj = st_.radius[j] - 0.5 * overlap;
        const double share = i == j ? 0.5 : 1.0;
        Spring spring{bodyOf(i), bodyOf(j), nrm, arm(i, ai * nrm), image.vector(arm(j, aj * image.vector(-nrm))),
                      share * law.kn, share * law.ks};
        spring.signJ = image.sign;
        spring.detJ = image.det;
        springs.push_back(spring);
    }

    // K x: each spring's force from the relative displacement of its contact point, on both bodies
    std::vector<Motion> x(bodies), y(bodies);
    auto applyStiffness = [&] {
        std::fill(y.begin(), y.end(), Motion{});
        for (const Spring& s : springs) {
            Vec3 delta = -(x[s.bodyI].u + x[s.bodyI].theta.cross(s.armI));
            if (s.bodyJ < bodies)
                delta += s.signJ.cwiseProduct(x[s.bodyJ].u) + (s.detJ * s.signJ.cwiseProduct(x[s.bodyJ].theta)).cross(s.armJ);
            const double normal = delta.dot(s.normal);
            const Vec3 force = s.kn * normal * s.normal + s.ks * (delta - normal * s.normal);
            y[s.bodyI].u -= force;
            y[s.bodyI].theta -= s.armI.cross(force);
            if (s.bodyJ < bodies) {
                y[s.bodyJ].u += s.signJ.cwiseProduct(force);
                y[s.bodyJ].theta += s.detJ * s.signJ.cwiseProduct(s.armJ.cross(force));
            }
        }
        for (std::size_t b = 0; b < bodies; ++b) mask(b, y[b]);
    };
    auto massNorm2 = [&](const std::vector<Motion>& v) {
        double total = 0;
        for (std::size_t b = 0; b < bodies; ++b) {
            const Motion m = applyMass(b, v[b], false);
            total += v[b].u.dot(m.u) + v[b].theta.dot(m.theta);
        }
        return total;
    };

    // start from the last estimate's vector when the bodies are the same (a warm start), else a fixed one
    const bool warm = st_.stepModeTranslation.size() == n && st_.stepModeRotation.size() == n &&
                      st_.clumpStepModeTranslation.size() == clumps && st_.clumpStepModeRotation.size() == clumps && n > 0;
    if (warm) {
        for (std::size_t b = 0; b < bodies; ++b) {
            x[b].u = b < n ? st_.stepModeTranslation[b] : st_.clumpStepModeTranslation[b - n];
            x[b].theta = b < n ? st_.stepModeRotation[b] : st_.clumpStepModeRotation[b - n];
        }
    } else {
        for (std::size_t b = 0; b < bodies; ++b) {
            for (int k = 0; k < 3; ++k) {
                x[b].u[k] = startComponent(6 * b + k);
                x[b].theta[k] = startComponent(6 * b + 3 + k);
            }
            // rotations on the scale of translations over a radius, so both kinds of mode are in it
            const double radius = b < n ? st_.radius[b] : 1.0;
            x[b].theta /= b < n ? radius : 1.0;
        }
    }
    for (std::size_t b = 0; b < bodies; ++b) mask(b, x[b]);

    SpectralStep result;
    double norm2 = massNorm2(x);
    if (springs.empty() || !(norm2 > 0)) {
        for (auto* mode : {&st_.stepModeTranslation, &st_.stepModeRotation, &st_.clumpStepModeTranslation, &st_.clumpStepModeRotation})
            mode->clear();
        return result; // nothing touches: no limit from the contacts
    }
    double previous = 0;
    for (int it = 0; it < maxIterations; ++it) {
        applyStiffness();
        double xKx = 0;
        for (std::size_t b = 0; b < bodies; ++b) xKx += x[b].u.dot(y[b].u) + x[b].theta.dot(y[b].theta);
        const double rayleigh = xKx / norm2; // a lower bound on the largest eigenvalue, rising to it
        result.iterations = it + 1;
        result.largestEigenvalue = std::max(result.largestEigenvalue, rayleigh);
        for (std::size_t b = 0; b < bodies; ++b) x[b] = applyMass(b, y[b], true);
        norm2 = massNorm2(x);
        if (!(norm2 > 0)) break;
        const double unit = 1.0 / std::sqrt(norm2);
        for (Motion& m : x) {
            m.u *= unit;
            m.theta *= unit;
        }
        norm2 = 1.0;
        result.relativeChange = previous > 0 ? std::abs(rayleigh - previous) / rayleigh : 1.0;
        if (it > 0 && result.relativeChange < tolerance) break;
        previous = rayleigh;
    }
    st_.stepModeTranslation.resize(n);
    st_.stepModeRotation.resize(n);
    st_.clumpStepModeTranslation.resize(clumps);
    st_.clumpStepModeRotation.resize(clumps);
    for (std::size_t b = 0; b < bodies; ++b) {
        (b < n ? st_.stepModeTranslation[b] : st_.clumpStepModeTranslation[b - n]) = x[b].u;
        (b < n ? st_.stepModeRotation[b] : st_.clumpStepModeRotation[b - n]) = x[b].theta;
    }
    result.contacts = springs.size();
    result.criticalStep = result.largestEigenvalue > 0 ? 2.0 / std::sqrt(result.largestEigenvalue) : INFINITY;
    return result;
}

} // namespace bdem::core
