#pragma once
// PFC's local damping, the force each degree of freedom loses per step.

#include <cmath>

namespace bdem::core {

/// Local damping of one force component: -alpha |F| sign(v), 0 for v = 0 (or NaN). Without a branch:
/// in a bed near rest the sign of a velocity component is a coin toss, and the two branches this had
/// were a quarter of the gather's time. For every finite force the product by -1, 0 or +1 gives the
/// bits the branches gave (-(alpha |F|), +0 or alpha |F|).
[[gnu::always_inline]] inline double localDampingForce(double force, double velocity, double alpha) {
    const double sign = static_cast<double>(static_cast<int>(velocity < 0) - static_cast<int>(velocity > 0));
    return alpha * std::abs(force) * sign;
}

} // namespace bdem::core
