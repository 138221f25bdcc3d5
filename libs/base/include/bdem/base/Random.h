#pragma once
// xoshiro256** (Blackman and Vigna): a small, fast generator whose whole state is four 64-bit words, so
// it can be saved in a stage and continued exactly. Seeded through splitmix64. Doubles come from the top
// 53 bits, so sequences are the same with every compiler and standard library.

#include <array>
#include <cmath>
#include <cstdint>
#include <numbers>
#include <vector>

namespace bdem {

class Random {
public:
    explicit Random(std::uint64_t seed = 1) {
        for (auto& word : s_) {
            seed += 0x9e3779b97f4a7c15ull;
            std::uint64_t z = seed;
            z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ull;
            z = (z ^ (z >> 27)) * 0x94d049bb133111ebull;
            word = z ^ (z >> 31);
        }
    }
    std::uint64_t next() {
        const std::uint64_t result = rotl(s_[1] * 5, 7) * 9;
        const std::uint64_t t = s_[1] << 17;
        s_[2] ^= s_[0];
        s_[3] ^= s_[1];
        s_[1] ^= s_[2];
        s_[0] ^= s_[3];
        s_[2] ^= t;
        s_[3] = rotl(s_[3], 45);
        return result;
    }
    /// Uniform in [0, 1).
    double uniform() { return static_cast<double>(next() >> 11) * 0x1.0p-53; }
    double uniform(double lo, double hi) { return lo + (hi - lo) * uniform(); }
    /// Uniform integer in [0, n).
    std::size_t index(std::size_t n) { return static_cast<std::size_t>(uniform() * static_cast<double>(n)); }
    /// Standard normal (Box-Muller; one value per call).
    double normal() {
        const double u = 1.0 - uniform(), v = uniform();
        return std::sqrt(-2.0 * std::log(u)) * std::cos(2.0 * std::numbers::pi * v);
    }

    std::vector<std::uint64_t> state() const { return {s_.begin(), s_.end()}; }
    /// Restore a saved state; returns false (and changes nothing) when it is not four words.
    bool restore(const std::vector<std::uint64_t>& words) {
        if (words.size() != 4) return false;
        for (int k = 0; k < 4; ++k) s_[k] = words[k];
        return true;
    }

private:
    static std::uint64_t rotl(std::uint64_t x, int k) { return (x << k) | (x >> (64 - k)); }
    std::array<std::uint64_t, 4> s_{};
};

} // namespace bdem
