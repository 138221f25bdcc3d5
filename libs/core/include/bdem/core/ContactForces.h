#pragma once
// The linear contact law in its parts, one small function each, so the force kernel reads as the law
// and each part is tested against its analytic answer (tests/unit/core/ContactForcesTest.cpp). Forces
// are on body i of a pair; n is the unit normal from i to j; a positive normal force is compressive.

#include "bdem/core/Material.h"
#include "bdem/core/Types.h"

#include <cmath>

namespace bdem::core::contact {

/// y += a x, one component at a time: same arithmetic as Eigen's expression, but the force kernel is
/// large enough that the compiler stops inlining Eigen's assignment loops there (measured: 9 % of a
/// bonded bed's step went to those calls).
[[gnu::always_inline]] inline void addScaled(Vec3& y, double a, const Vec3& x) {
    y[0] += a * x[0];
    y[1] += a * x[1];
    y[2] += a * x[2];
}

/// Normal spring: kn times the overlap; negative in tension, which only an intact bond can carry [N].
[[gnu::always_inline]] inline double normalSpring(double kn, double overlap) { return kn * overlap; }

/// Strain energy of the normal spring at this overlap (in tension too, for a bond) [J]. The one place
/// the engine says it: the force kernel, the energy ledger and the bond-break record use it.
[[gnu::always_inline]] inline double normalSpringEnergy(double kn, double overlap) { return 0.5 * kn * overlap * overlap; }
/// Strain energy of the shear spring from the force it holds (0 for a rigid spring) [J].
[[gnu::always_inline]] inline double shearSpringEnergy(const Vec3& shear, double ks) {
    return ks > 0 ? 0.5 * shear.squaredNorm() / ks : 0.0;
}

/// Turn a stored shear force into the current contact plane, and with the pair's spin about the normal,
/// keeping its magnitude: an incremental shear spring must not grow or shrink under a rigid rotation.
[[gnu::always_inline]] inline void rotateShearIntoPlane(Vec3& shear, const Vec3& n, double spinAboutNormal, double dt) {
    const double before = shear.squaredNorm();
    if (before == 0.0) return;
    addScaled(shear, -shear.dot(n), n);
    addScaled(shear, spinAboutNormal * dt, n.cross(shear));
    const double after = shear.squaredNorm();
    if (after > 0.0) shear *= std::sqrt(before / after);
}

/// Incremental shear: the spring takes ks times the tangential relative displacement of this step.
[[gnu::always_inline]] inline void addShearIncrement(Vec3& shear, double ks, double dt, const Vec3& tangentialVelocity) {
    addScaled(shear, ks * dt, tangentialVelocity);
}

/// Coulomb cap: a shear force above `limit` slides back onto it. Returns the magnitude it had before
/// (for the energy the caller books), or a negative number when it held.
[[gnu::always_inline]] inline double coulombCap(Vec3& shear, double limit) {
    const double s2 = shear.squaredNorm();
    if (!(s2 > limit * limit)) return -1.0;
    const double magnitude = std::sqrt(s2);
    shear *= limit / magnitude;
    return magnitude;
}
/// Work done in sliding from `magnitude` back to `limit` (the spring's relaxation along the slip) [J].
[[gnu::always_inline]] inline double slipWork(double magnitude, double limit, double ks) {
    return ks > 0 ? limit * (magnitude - limit) / ks : 0.0;
}

/// Viscous dashpots in parallel with the springs (c = dashpot coefficient * sqrt(effective mass)).
struct Viscous {
    double normal; ///< to subtract from the compressive normal force [N]
    Vec3 shear;    ///< to add to the shear force [N]
    double power;  ///< dissipated [W]
};
[[gnu::always_inline]] inline Viscous dashpots(const ContactLaw& law, double rootEffectiveMass, double vn, const Vec3& vt) {
    const double cn = law.dashpotNormal * rootEffectiveMass;
    const double cs = law.dashpotShear * rootEffectiveMass;
    return {cn * vn, cs * vt, cn * vn * vn + cs * vt.squaredNorm()};
}

/// What an intact contact bond does under the current forces: a tensile normal force at its normal
/// strength breaks it in tension; otherwise a shear force at its shear strength breaks it in shear.
enum class BondFate { Holds, BreaksInTension, BreaksInShear };
[[gnu::always_inline]] inline BondFate bondFate(double normal, double shearMagnitude, const BondStrength& strength) {
    if (-normal >= strength.normal) return BondFate::BreaksInTension;
    if (shearMagnitude >= strength.shear) return BondFate::BreaksInShear;
    return BondFate::Holds;
}

/// The total force on body i from its normal force (compressive positive) and shear force.
[[gnu::always_inline]] inline Vec3 contactForce(double normal, const Vec3& shear, const Vec3& n) { return shear - normal * n; }

} // namespace bdem::core::contact
