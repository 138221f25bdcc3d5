#pragma once
// Template part of Gradation.h.
#include "bdem/base/Random.h"

#include <algorithm>
#include <cmath>

namespace bdem::ballast {

namespace detail {
/// Draw d in [a, b] with density proportional to d^-3.
inline double drawInverseCube(double a, double b, double u) {
    const double ia = 1.0 / (a * a), ib = 1.0 / (b * b);
    return 1.0 / std::sqrt(ia - u * (ia - ib));
}
} // namespace detail

template <class Make, class MassOf>
auto drawParticlesByMass(const SieveCurve& curve, double smallestSize, double totalMass, Random& rng, Make&& make,
                         MassOf&& massOf) -> std::vector<decltype(make(0.0))> {
    std::vector<decltype(make(0.0))> particles;
    double previousSize = smallestSize, previousPassing = 0.0;
    for (std::size_t k = 0; k < curve.size.size(); ++k) {
        const double share = (curve.passing[k] - previousPassing) / 100.0 * totalMass;
        const double lo = previousSize, hi = curve.size[k];
        previousSize = hi;
        previousPassing = curve.passing[k];
        if (share <= 0 || hi <= lo) continue;
        double held = 0;
        for (;;) {
            auto particle = make(detail::drawInverseCube(lo, hi, rng.uniform()));
            const double m = massOf(particle);
            // keep the particle if that brings the interval closer to its share than stopping does
            if (held + m - share > share - held) break;
            held += m;
            particles.push_back(std::move(particle));
        }
    }
    for (std::size_t k = particles.size(); k > 1; --k) std::swap(particles[k - 1], particles[rng.index(k)]);
    return particles;
}

} // namespace bdem::ballast
