#pragma once
// Surface and bulk properties of spheres and walls, and how two of them combine into one contact law.

#include <string>

namespace bdem::core {

/// How the stiffness of a contact follows from the two bodies' stiffness values.
enum class StiffnessConvention {
    /// PFC 4: each ball (and wall) carries kn, ks; a contact takes them in series, k = k1 k2 / (k1 + k2).
    PerBallSeries,
    /// Each value is already the contact's stiffness; for two different materials the smaller is used.
    PerContact
};

/// Properties of a sphere material. Stiffness meaning depends on the StiffnessConvention.
struct Material {
    std::string name = "material";
    double normalStiffness = 1e8; ///< kn [N/m]
    double shearStiffness = 1e8;  ///< ks [N/m]
    double friction = 0.5;        ///< Coulomb coefficient mu [-]
    double density = 2600.0;      ///< [kg/m^3]
    /// Normal restitution for the optional viscous dashpot; 1 means no dashpot.
    double normalRestitution = 1.0;
    /// Shear restitution for the optional shear dashpot; 1 means no dashpot.
    double shearRestitution = 1.0;

    /// Throws InputError naming the offending parameter and its allowed range.
    void validate() const;
};

/// Properties of a wall's surface, combined with a sphere's material by the same convention.
struct WallMaterial {
    std::string name = "wall";
    double normalStiffness = 1e9; ///< kn [N/m]
    double shearStiffness = 1e9;  ///< ks [N/m]
    double friction = 0.5;        ///< mu [-]
    double normalRestitution = 1.0;
    double shearRestitution = 1.0;

    void validate() const;
};

/// The resolved law of one contact type (material pair or material-wall pair).
struct ContactLaw {
    double kn = 0, ks = 0, mu = 0;
    double zetaNormal = 0; ///< damping ratio of the normal dashpot (0: none)
    double zetaShear = 0;  ///< damping ratio of the shear dashpot (0: none)
    /// Dashpot coefficients per sqrt(effective mass): c = dashpot * sqrt(m_eff) = 2 zeta sqrt(k m_eff).
    double dashpotNormal = 0, dashpotShear = 0;
};

/// Damping ratio of a linear spring-dashpot giving restitution e: zeta = -ln e / sqrt(pi^2 + ln^2 e).
double dampingRatioForRestitution(double restitution);

/// Combine two stiffness values according to the convention.
double combineStiffness(double a, double b, StiffnessConvention convention);

ContactLaw combine(const Material& a, const Material& b, StiffnessConvention convention);
ContactLaw combine(const Material& a, const WallMaterial& w, StiffnessConvention convention);

/// Strength of a contact bond [N]. Both must be positive.
struct BondStrength {
    double normal = 3000.0; ///< tensile normal force at failure [N]
    double shear = 3000.0;  ///< shear force magnitude at failure [N]
};

} // namespace bdem::core
