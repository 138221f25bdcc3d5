#pragma once
// The materials of a ballast case (Table 1 of the reference study by default).

#include "bdem/core/Material.h"

namespace bdem::ballast {

struct MaterialSet {
    core::Material ballast{"ballast", 1e8, 1e8, 0.5, 2600.0, 1.0, 1.0};
    core::Material sleeper{"sleeper", 5e7, 5e7, 0.5, 2800.0, 1.0, 1.0};
    core::WallMaterial wall{"wall", 1e9, 1e9, 0.5, 1.0, 1.0};
    core::BondStrength bond{3000.0, 3000.0};
    core::StiffnessConvention convention = core::StiffnessConvention::PerBallSeries;
};

} // namespace bdem::ballast
