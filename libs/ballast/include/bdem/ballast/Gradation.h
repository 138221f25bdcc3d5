#pragma once
// Sieve curves and particle-size sampling by mass.

#include <filesystem>
#include <string>
#include <vector>

namespace bdem {
class Random;
}

namespace bdem::ballast {

/// A grading curve: mass percent passing at increasing sieve sizes, optionally with a band.
struct SieveCurve {
    std::vector<double> size;    ///< sieve aperture [m], increasing
    std::vector<double> passing; ///< mass percent passing [%], non-decreasing, last = 100
    std::vector<double> lower, upper; ///< band limits [%] (empty when not given)
    /// Throws InputError naming `where` when sizes are not increasing, percentages not within 0-100 or
    /// not non-decreasing, the last is not 100, or a band does not contain the curve.
    void validate(const std::string& where) const;
};

/// TB/T 2140-2008 special grade: 22.4/31.5/40/50/63 mm at the midline of the band
/// (1.5/13/47.5/84.5/100 %), band 0-3/1-25/30-65/70-99/100.
SieveCurve specialGradeMidline();

/// Read a CSV with columns "sieve size [mm], passing [%]" and optionally "lower [%], upper [%]"; one
/// header line; '#' comments. Sizes are converted to metres.
SieveCurve readSieveCurve(const std::filesystem::path& file);

/// Particles drawn so that their mass distribution follows the curve.
///
/// Scheme (stratified by mass): the curve is linear in mass between sieves. For each interval
/// [d_k, d_k+1] with mass fraction f_k, particles are drawn and added until the interval holds
/// f_k * totalMass (the last one is kept when that brings the interval closer to its share). Within an
/// interval, the number density is proportional to d^-3 (cumulative mass linear in d, as the curve
/// is), drawn by inverting its distribution. Below the first sieve the interval starts at
/// `smallestSize`. The filling uses the
/// real particle masses, shape included: `make(d)` builds the particle for size d and `massOf(p)` gives
/// its mass. The list is shuffled at the end.
template <class Make, class MassOf>
auto drawParticlesByMass(const SieveCurve& curve, double smallestSize, double totalMass, Random& rng, Make&& make,
                         MassOf&& massOf) -> std::vector<decltype(make(0.0))>;

/// Mass percent passing each sieve for particles of given sieve sizes and masses.
std::vector<double> achievedPassing(const SieveCurve& curve, const std::vector<double>& sieveSizes,
                                    const std::vector<double>& masses);

} // namespace bdem::ballast

#include "bdem/ballast/GradationImpl.h"
