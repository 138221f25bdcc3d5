#pragma once
// The trigonometry of a rigid body's rotation within one step, where the angle is tiny.

#include <cmath>

namespace bdem::core {

struct SineCosine {
    double sine;
    double cosine;
};

/// Sine and cosine of an angle. Within a step a clump turns by omega dt, some 1e-4 rad: below 1e-3 rad
/// the Taylor series to the fifth power (sine) and fourth (cosine) are exact to below a millionth of
/// an ulp, below 0.1 rad the series to the tenth power to below a hundredth; larger angles go to libm.
/// The short series matters: the five drifts of a clump's rotation run one after another, each on the
/// last one's result, so the step waits for each sine, and libm's two calls per drift were a sixth of a
/// rigid bed's step.
inline SineCosine sineCosine(double angle) {
    const double a2 = angle * angle;
    if (std::abs(angle) < 1e-3)
        return {angle + angle * a2 * (-1.0 / 6 + a2 * (1.0 / 120)), 1 + a2 * (-0.5 + a2 * (1.0 / 24))};
    if (!(std::abs(angle) < 0.1)) return {std::sin(angle), std::cos(angle)};
    const double sine = angle + angle * a2 * (-1.0 / 6 + a2 * (1.0 / 120 + a2 * (-1.0 / 5040 + a2 * (1.0 / 362880))));
    const double cosine =
        1 + a2 * (-0.5 + a2 * (1.0 / 24 + a2 * (-1.0 / 720 + a2 * (1.0 / 40320 + a2 * (-1.0 / 3628800)))));
    return {sine, cosine};
}

} // namespace bdem::core
