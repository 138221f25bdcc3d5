// The critical time step of the central-difference scheme from a bound on the largest eigenfrequency
// of the current contacts and bonds, and density scaling for quasi-static phases.
#include "Geometry.h"
#include "bdem/base/Error.h"
#include "bdem/core/Simulation.h"

#include <algorithm>
#include <cmath>

namespace bdem::core {

double Simulation::largestFreeBound(const std::vector<double>& sphereSum, const std::vector<double>& clumpSum) const {
    // a body with every degree of freedom prescribed has no mode of its own to go unstable
    double largest = 0;
    for (std::size_t s = 0; s < sphereSum.size(); ++s)
        if (st_.clump[s] < 0 && st_.dofs[s] != FixAll) largest = std::max(largest, sphereSum[s]);
    for (std::size_t c = 0; c < clumpSum.size(); ++c)
        if (st_.clumpDofs[c] != FixAll) largest = std::max(largest, clumpSum[c]);
    return largest;
}

double Simulation::criticalTimeStep() {
    ensureReady();
    std::vector<double> sphereSum, clumpSum;
    bodyEigenBounds(sphereSum, clumpSum);
    const double largest = largestFreeBound(sphereSum, clumpSum);
    return largest > 0 ? 2.0 / std::sqrt(largest) : INFINITY;
}

double Simulation::scaleInertiaForStep(double factor) {
    if (!(factor >= 1.0)) throw InputError("density scaling: the step factor must be at least 1, got " + formatNumber(factor));
    ensureReady();
    removeInertiaScaling();
    std::vector<double> sphereSum, clumpSum;
    bodyEigenBounds(sphereSum, clumpSum);
    const double largest = largestFreeBound(sphereSum, clumpSum);
    if (!(largest > 0) || factor == 1.0) return 1.0;
    const double target = largest / (factor * factor);
    sphereScale_.assign(sphereSum.size(), 1.0);
    clumpScale_.assign(clumpSum.size(), 1.0);
    double most = 1.0;
    for (std::size_t s = 0; s < sphereSum.size(); ++s) {
        if (st_.clump[s] >= 0 || st_.dofs[s] == FixAll || sphereSum[s] <= target) continue;
        sphereScale_[s] = sphereSum[s] / target;
        st_.inverseMass[s] /= sphereScale_[s];
        st_.inverseInertia[s] /= sphereScale_[s];
        most = std::max(most, sphereScale_[s]);
    }
    for (std::size_t c = 0; c < clumpSum.size(); ++c) {
        if (st_.clumpDofs[c] == FixAll || clumpSum[c] <= target) continue;
        clumpScale_[c] = clumpSum[c] / target;
        st_.clumpAngularMomentum[c] *= clumpScale_[c]; // the same spin
        most = std::max(most, clumpScale_[c]);
    }
    if (st_.timeStepSafety > 0) refreshTimeStep();
    return most;
}

void Simulation::removeInertiaScaling() {
    if (sphereScale_.empty()) return;
    for (std::size_t s = 0; s < sphereScale_.size(); ++s) {
        st_.inverseMass[s] *= sphereScale_[s];
        st_.inverseInertia[s] *= sphereScale_[s];
    }
    for (std::size_t c = 0; c < clumpScale_.size(); ++c) st_.clumpAngularMomentum[c] /= clumpScale_[c];
    sphereScale_.clear();
    clumpScale_.clear();
    if (st_.timeStepSafety > 0) refreshTimeStep();
}

double Simulation::limitingTimeStep() {
    if (st_.settings.stepLimit == StepLimit::Bound) return criticalTimeStep();
    // The contacts of now by power iteration: its Rayleigh quotient rises to the largest eigenvalue from
    // below, and 1 % covers what it has left (0.4 % on the bonded bed of tests/physics/SpectralStepTest).
    // Contacts that close before the next estimate (the next rebuild) raise the largest eigenvalue, one
    // contact by at most its own (Weyl's inequality): the margin is the largest such eigenvalue of a
    // candidate that does not touch yet, on the assumption that a body gains at most one contact between
    // two rebuilds; the safety factor (0.5: omega dt <= 1, a factor 4 in the eigenvalue) covers more.
    // The bound over every candidate holds too, and where few contacts touch it is the smaller.
    constexpr double kIterationMargin = 0.01;
    const SpectralStep spectral = spectralTimeStep(200, 1e-4);
    std::vector<double> sphereSum, clumpSum;
    bodyEigenBounds(sphereSum, clumpSum, BoundPart::LargestOpen);
    const double spectralLimit = spectral.largestEigenvalue * (1.0 + kIterationMargin) + largestFreeBound(sphereSum, clumpSum);
    bodyEigenBounds(sphereSum, clumpSum, BoundPart::AllSummed);
    const double largest = std::min(spectralLimit, largestFreeBound(sphereSum, clumpSum));
    return largest > 0 ? 2.0 / std::sqrt(largest) : INFINITY;
}

void Simulation::bodyEigenBounds(std::vector<double>& sphereSum, std::vector<double>& clumpSum, BoundPart part) const {
    const bool openOnly = part == BoundPart::LargestOpen;
    // Bound on the largest eigenvalue of M^-1/2 K M^-1/2: for each contact c, lambda_c bounds the
    // contact's own block; by Cauchy-Schwarz the system's largest eigenvalue is at most the largest
    // over bodies of the sum of lambda_c over that body's contacts. For spheres the normal and the two
    // shear-rotation modes of a contact are orthogonal, so lambda_c is their maximum (exact for one
    // contact); a clump's arms are not along the normal, so its contacts use the trace, which is larger.
    // Central difference is stable for omega dt < 2.
    const std::size_t n = st_.radius.size();
    const std::size_t clumps = st_.clumpMass.size();
    const std::size_t materialCount = st_.materials.size();
    sphereSum.assign(n, 0.0);
    clumpSum.assign(clumps, 0.0);

    struct Side {
        double invMass = 0, rotational = 0; // rotational: arm^2 / I for the shear mode
        double normalRotational = 0;        // |arm x n|^2 / I, clumps only
        bool clump = false;
    };
    auto side = [&](std::size_t s, const Vec3& contactPoint, const Vec3& nrm, double arm) {
        Side out;
        const int c = st_.clump[s];
        if (c < 0) {
            const bool fixedTranslation = (st_.dofs[s] & FixTranslation) == FixTranslation;
            out.invMass = fixedTranslation ? 0.0 : st_.inverseMass[s];
            out.rotational = (st_.dofs[s] & FixRotation) ? 0.0 : arm * arm * st_.inverseInertia[s];
            return out;
        }
        out.clump = true;
        const Vec3 r = contactPoint - st_.clumpPosition[c];
        const double scale = clumpScale(static_cast<std::size_t>(c));
        const double invI = (st_.clumpDofs[c] & FixRotation) ? 0.0 : 1.0 / (scale * st_.clumpInertia[c].minCoeff());
        out.invMass = (st_.clumpDofs[c] & FixTranslation) == FixTranslation ? 0.0 : 1.0 / (scale * st_.clumpMass[c]);
        out.rotational = (r.squaredNorm() + r.dot(nrm) * r.dot(nrm)) * invI;
        out.normalRotational = r.cross(nrm).squaredNorm() * invI;
        return out;
    };
    auto lambda = [](const ContactLaw& law, const Side& a, const Side& b) {
        const double normal = law.kn * (a.invMass + b.invMass + a.normalRotational + b.normalRotational);
        const double shear = law.ks * (a.invMass + b.invMass + a.rotational + b.rotational);
        if (a.clump || b.clump) return normal + law.ks * (a.invMass + b.invMass) + shear; // trace bound
        return std::max(normal, shear);
    };
    auto addTo = [&](std::size_t s, double value) {
        double& sum = st_.clump[s] >= 0 ? clumpSum[st_.clump[s]] : sphereSum[s];
        sum = openOnly ? std::max(sum, value) : sum + value;
    };
    for (std::size_t i = 0; i < n; ++i) {
        for (int p = st_.pairStart[i]; p < st_.pairStart[i + 1]; ++p) {
            const std::size_t j = static_cast<std::size_t>(st_.pairJ[p]);
            const Vec3 d = pairSeparation(p, st_.position[i], st_.position[j]);
            const double dist = d.norm();
            if (openOnly && (st_.pairBond[p] >= 0 || dist < st_.radius[i] + st_.radius[j])) continue;
            const Vec3 nrm = dist > 0 ? Vec3(d / dist) : Vec3::UnitZ();
            const double overlap = std::max(0.0, st_.radius[i] + st_.radius[j] - dist);
            const double ai = st_.radius[i] - 0.5 * overlap, aj = st_.radius[j] - 0.5 * overlap;
            const Vec3 point = st_.position[i] + ai * nrm;
            // j sees the contact point through its image: whole periods away across a periodic boundary
            Vec3 pointOfJ = point;
            if (!pairShift_.empty()) pointOfJ[st_.settings.periodicAxis] += pairShift_[p];
            const ContactLaw& law = pairLaw_[static_cast<std::size_t>(st_.material[i]) * materialCount + st_.material[j]];
            const double value = lambda(law, side(i, point, nrm, ai), side(j, pointOfJ, -nrm, aj));
            addTo(i, value);
            addTo(j, value);
        }
        for (int k = st_.wallStart[i]; k < st_.wallStart[i + 1]; ++k) {
            const ContactLaw& law =
                wallLaw_[static_cast<std::size_t>(st_.wallContactWall[k]) * materialCount + st_.material[i]];
            const Wall& wall = st_.walls[st_.wallContactWall[k]];
            // the direction from the sphere's centre to the wall: a facet's closest point, not an assumed axis
            const detail::WallGeometry geometry =
                detail::wallContactGeometry(wall, st_.wallContactFacet[k], wallSidePosition(i, st_.position[i]));
            if (openOnly && geometry.distance < st_.radius[i]) continue;
            const Vec3 nrm = geometry.normal;
            const Vec3 point = st_.position[i] + st_.radius[i] * nrm;
            addTo(i, lambda(law, side(i, point, nrm, st_.radius[i]), Side{}));
        }
    }
    // a mirror pair is a contact of i with j's image: j's side is its own, seen through the mirror (the
    // bound takes no account of direction). A sphere and its own image move oppositely: the pair's two
    // sides are both the sphere's, and it counts once.
    for (std::size_t k = 0; k < st_.mirrorI.size(); ++k) {
        const std::size_t i = static_cast<std::size_t>(st_.mirrorI[k]), j = static_cast<std::size_t>(st_.mirrorJ[k]);
        const MirrorImage image(st_.settings, st_.mirrorImage[k]);
        const Vec3 d = nearestImage(image.point(st_.position[j]) - st_.position[i]);
        const double dist = d.norm();
        if (openOnly && dist < st_.radius[i] + st_.radius[j]) continue;
        const Vec3 nrm = dist > 0 ? Vec3(d / dist) : Vec3::UnitZ();
        const double overlap = std::max(0.0, st_.radius[i] + st_.radius[j] - dist);
        const double ai = st_.radius[i] - 0.5 * overlap, aj = st_.radius[j] - 0.5 * overlap;
        const Vec3 point = st_.position[i] + ai * nrm;
        // the contact point and normal as j sees them: its image's, mirrored back
        const Vec3 normalOfJ = image.vector(-nrm);
        const Vec3 pointOfJ = st_.position[j] + aj * normalOfJ;
        const ContactLaw& law = pairLaw_[static_cast<std::size_t>(st_.material[i]) * materialCount + st_.material[j]];
        const double value = lambda(law, side(i, point, nrm, ai), side(j, pointOfJ, normalOfJ, aj));
        addTo(i, value);
        if (j != i) addTo(j, value);
    }
}

} // namespace bdem::core
