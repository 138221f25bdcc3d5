#include "bdem/core/Material.h"

#include "bdem/base/Error.h"

#include <algorithm>
#include <cmath>
#include <numbers>

namespace bdem::core {

namespace {
void validateSurface(const std::string& where, double kn, double ks, double mu, double en, double es) {
    requirePositive(kn, where, "normalStiffness");
    requireNonNegative(ks, where, "shearStiffness");
    requireNonNegative(mu, where, "friction");
    requireInRange(en, 0.0, 1.0, false, true, where, "normalRestitution");
    requireInRange(es, 0.0, 1.0, false, true, where, "shearRestitution");
}
} // namespace

void Material::validate() const {
    const std::string where = "material '" + name + "'";
    validateSurface(where, normalStiffness, shearStiffness, friction, normalRestitution, shearRestitution);
    requirePositive(density, where, "density");
}

void WallMaterial::validate() const {
    validateSurface("wall material '" + name + "'", normalStiffness, shearStiffness, friction,
                    normalRestitution, shearRestitution);
}

double dampingRatioForRestitution(double e) {
    if (e >= 1.0) return 0.0;
    const double l = std::log(e);
    return -l / std::sqrt(std::numbers::pi * std::numbers::pi + l * l);
}

double combineStiffness(double a, double b, StiffnessConvention convention) {
    if (convention == StiffnessConvention::PerContact) return std::min(a, b);
    if (a <= 0 || b <= 0) return 0.0;
    return a * b / (a + b);
}

namespace {
ContactLaw withDashpots(ContactLaw law) {
    law.dashpotNormal = 2.0 * law.zetaNormal * std::sqrt(law.kn);
    law.dashpotShear = 2.0 * law.zetaShear * std::sqrt(law.ks);
    return law;
}
} // namespace

ContactLaw combine(const Material& a, const Material& b, StiffnessConvention convention) {
    ContactLaw law;
    law.kn = combineStiffness(a.normalStiffness, b.normalStiffness, convention);
    law.ks = combineStiffness(a.shearStiffness, b.shearStiffness, convention);
    law.mu = std::min(a.friction, b.friction); // PFC takes the smaller coefficient
    law.zetaNormal = dampingRatioForRestitution(std::min(a.normalRestitution, b.normalRestitution));
    law.zetaShear = dampingRatioForRestitution(std::min(a.shearRestitution, b.shearRestitution));
    return withDashpots(law);
}

ContactLaw combine(const Material& a, const WallMaterial& w, StiffnessConvention convention) {
    ContactLaw law;
    if (convention == StiffnessConvention::PerContact) {
        // A wall's value is the stiffness of the contacts it makes.
        law.kn = w.normalStiffness;
        law.ks = w.shearStiffness;
    } else {
        law.kn = combineStiffness(a.normalStiffness, w.normalStiffness, convention);
        law.ks = combineStiffness(a.shearStiffness, w.shearStiffness, convention);
    }
    law.mu = std::min(a.friction, w.friction);
    law.zetaNormal = dampingRatioForRestitution(std::min(a.normalRestitution, w.normalRestitution));
    law.zetaShear = dampingRatioForRestitution(std::min(a.shearRestitution, w.shearRestitution));
    return withDashpots(law);
}

} // namespace bdem::core
