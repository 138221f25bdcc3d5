#pragma once
// The contact law of ContactForces.h on four pairs at once (the sliding contact, and the intact bond
// that holds), for the pair kernel of Step.cpp. Each lane does exactly the operations of the scalar law,
// in the same order and without fused multiply-adds, so the result is the same bits as the scalar
// kernel's (tests/physics/VectorKernelTest.cpp holds the two to that). Only the pairs that touch (or
// are bonded) come here, gathered into a structure of arrays: the law's 200-odd floating-point
// operations then run on full vector registers instead of one lane of them.
//
// The GCC vector types lower to whatever the target has: two SSE2 registers on a plain x86-64 build,
// one AVX register in lawOnLanesAvx2, which the kernel calls where the processor has AVX2 (no FMA is
// enabled there, so no product is fused into a sum and the bits stay those of the scalar law).

#include <cstddef>
#include <cstdint>
#include <cstring>
#include <vector>

// The helpers that take and return packs are always inlined, so their calling convention (which differs
// with and without AVX) never applies; GCC warns about it all the same.
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wpsabi"

namespace bdem::core::lanes {

constexpr int kWidth = 4;
using Pack = double __attribute__((vector_size(32)));

/// The fields of one lane, each an array of `capacity` doubles in one buffer.
enum Field : int {
    // inputs
    Dx, Dy, Dz, Dist2, Ri, Rj,
    Vix, Viy, Viz, Wix, Wiy, Wiz, Vjx, Vjy, Vjz, Wjx, Wjy, Wjz,
    Sx, Sy, Sz, // the stored shear spring force, updated in place
    Kn, Ks, Mu, DashpotNormal, DashpotShear, RootEffectiveMass, Bonded,
    // outputs
    Fx, Fy, Fz,       // force on i
    TjX, TjY, TjZ,    // torque on j: aj n x Fs
    TiX, TiY, TiZ,    // torque on i: ai n x Fs, as the scalar kernel adds it
    Overlap, Ai, Normal /* of the spring, before the dashpot */, ShearMagnitude,
    Capped, SlipWork, DashpotWork,
    FieldCount
};

/// The lanes of a chunk, four at a time: pack q holds field f of its lanes at [(q FieldCount + f) 4, + 4),
/// so a lane's fields lie at fixed offsets from one pointer and a field of a pack is one vector load.
class Block {
public:
    void reserve(std::size_t lanes) {
        const std::size_t packs = (lanes + kWidth - 1) / kWidth;
        if (packs * kWidth * FieldCount > buffer_.size()) buffer_.assign(packs * kWidth * FieldCount, 0.0);
    }
    /// Lane k's field f is lane(k)[f * kWidth].
    double* lane(std::size_t k) { return buffer_.data() + (k / kWidth) * (kWidth * FieldCount) + k % kWidth; }
    double* data() { return buffer_.data(); }

private:
    std::vector<double> buffer_;
};

namespace detail {

[[gnu::always_inline]] inline Pack load(const double* p) {
    Pack v;
    std::memcpy(&v, p, sizeof v);
    return v;
}
[[gnu::always_inline]] inline void store(double* p, Pack v) { std::memcpy(p, &v, sizeof v); }
[[gnu::always_inline]] inline Pack root(Pack a) {
    Pack r;
    for (int l = 0; l < kWidth; ++l) r[l] = __builtin_sqrt(a[l]);
    return r;
}
template <class M>
[[gnu::always_inline]] inline Pack select(M mask, Pack yes, Pack no) {
    return mask ? yes : no;
}

/// The law on lanes [0, count) of the buffer (count a multiple of kWidth).
template <bool kDashpot, bool kEnergy, bool kBonds>
[[gnu::always_inline]] inline void lawOnLanes(double* base, std::size_t count, double dt) {
    for (double* pack = base; pack < base + count * FieldCount; pack += kWidth * FieldCount) {
        const auto in = [&](Field f) { return load(pack + static_cast<std::size_t>(f) * kWidth); };
        const auto out = [&](Field f, Pack v) { store(pack + static_cast<std::size_t>(f) * kWidth, v); };
        const Pack zero = {0.0, 0.0, 0.0, 0.0};
        const Pack dist = root(in(Dist2));
        const Pack inverse = 1.0 / dist;
        const Pack nx = in(Dx) * inverse, ny = in(Dy) * inverse, nz = in(Dz) * inverse;
        const Pack ri = in(Ri), rj = in(Rj);
        const Pack overlap = (ri + rj) - dist;
        const Pack ai = ri - 0.5 * overlap, aj = rj - 0.5 * overlap;
        const Pack wix = in(Wix), wiy = in(Wiy), wiz = in(Wiz), wjx = in(Wjx), wjy = in(Wjy), wjz = in(Wjz);
        // vRel = (vj - wj x (aj n)) - (vi + wi x (ai n))
        const Pack cjx = aj * nx, cjy = aj * ny, cjz = aj * nz;
        const Pack cix = ai * nx, ciy = ai * ny, ciz = ai * nz;
        const Pack vrx = (in(Vjx) - (wjy * cjz - wjz * cjy)) - (in(Vix) + (wiy * ciz - wiz * ciy));
        const Pack vry = (in(Vjy) - (wjz * cjx - wjx * cjz)) - (in(Viy) + (wiz * cix - wix * ciz));
        const Pack vrz = (in(Vjz) - (wjx * cjy - wjy * cjx)) - (in(Viz) + (wix * ciy - wiy * cix));
        const Pack spin = 0.5 * ((((wix + wjx) * nx) + ((wiy + wjy) * ny)) + ((wiz + wjz) * nz));
        const Pack vn = ((vrx * nx) + (vry * ny)) + (vrz * nz);
        const Pack vtx = vrx - vn * nx, vty = vry - vn * ny, vtz = vrz - vn * nz;

        // turn the stored spring into the contact plane and with the spin, keeping its magnitude
        Pack sx = in(Sx), sy = in(Sy), sz = in(Sz);
        const Pack before = ((sx * sx) + (sy * sy)) + (sz * sz);
        const Pack along = -(((sx * nx) + (sy * ny)) + (sz * nz));
        Pack rx = sx + along * nx, ry = sy + along * ny, rz = sz + along * nz;
        const Pack turn = spin * dt;
        const Pack qx = ny * rz - nz * ry, qy = nz * rx - nx * rz, qz = nx * ry - ny * rx;
        rx = rx + turn * qx;
        ry = ry + turn * qy;
        rz = rz + turn * qz;
        const Pack after = ((rx * rx) + (ry * ry)) + (rz * rz);
        const auto rescale = after > zero;
        const Pack factor = root(before / after);
        rx = select(rescale, rx * factor, rx);
        ry = select(rescale, ry * factor, ry);
        rz = select(rescale, rz * factor, rz);
        const auto held = before == zero;
        sx = select(held, sx, rx);
        sy = select(held, sy, ry);
        sz = select(held, sz, rz);

        // the increment of this step
        const Pack ks = in(Ks);
        const Pack stiffDt = ks * dt;
        sx = sx + stiffDt * vtx;
        sy = sy + stiffDt * vty;
        sz = sz + stiffDt * vtz;
        Pack normal = in(Kn) * overlap;
        out(Normal, normal); // the spring's, which decides a bond's fate

        // Coulomb cap, on the sliding contacts only
        const Pack s2 = ((sx * sx) + (sy * sy)) + (sz * sz);
        if constexpr (kBonds) out(ShearMagnitude, root(s2));
        const Pack limit = in(Mu) * normal;
        auto capped = s2 > limit * limit;
        if constexpr (kBonds) capped = capped & (in(Bonded) == zero);
        const Pack magnitude = root(s2);
        const Pack cap = limit / magnitude;
        sx = select(capped, sx * cap, sx);
        sy = select(capped, sy * cap, sy);
        sz = select(capped, sz * cap, sz);
        out(Sx, sx);
        out(Sy, sy);
        out(Sz, sz);
        if constexpr (kEnergy) {
            out(Capped, select(capped, zero + 1.0, zero));
            out(SlipWork, select(ks > zero, limit * (magnitude - limit) / ks, zero));
        }

        Pack tx = sx, ty = sy, tz = sz; // the shear force with its dashpot
        if constexpr (kDashpot) {
            const Pack rootMass = in(RootEffectiveMass);
            const Pack cn = in(DashpotNormal) * rootMass, cs = in(DashpotShear) * rootMass;
            const Pack viscousNormal = cn * vn;
            normal = normal - viscousNormal;
            tx = tx + cs * vtx;
            ty = ty + cs * vty;
            tz = tz + cs * vtz;
            if constexpr (kEnergy)
                out(DashpotWork, (viscousNormal * vn + cs * (((vtx * vtx) + (vty * vty)) + (vtz * vtz))) * dt);
        }
        out(Fx, tx - normal * nx);
        out(Fy, ty - normal * ny);
        out(Fz, tz - normal * nz);
        const Pack mx = ny * tz - nz * ty, my = nz * tx - nx * tz, mz = nx * ty - ny * tx;
        out(TjX, aj * mx);
        out(TjY, aj * my);
        out(TjZ, aj * mz);
        out(TiX, ai * mx);
        out(TiY, ai * my);
        out(TiZ, ai * mz);
        out(Overlap, overlap);
        out(Ai, ai);
    }
}

} // namespace detail

#if defined(__x86_64__)
template <bool kDashpot, bool kEnergy, bool kBonds>
[[gnu::target("avx2"), gnu::noinline]] void lawOnLanesAvx2(double* base, std::size_t count, double dt) {
    detail::lawOnLanes<kDashpot, kEnergy, kBonds>(base, count, dt);
}
inline bool haveAvx2() {
    static const bool have = __builtin_cpu_supports("avx2");
    return have;
}
#endif

template <bool kDashpot, bool kEnergy, bool kBonds>
[[gnu::noinline]] void lawOnLanesPortable(double* base, std::size_t count, double dt) {
    detail::lawOnLanes<kDashpot, kEnergy, kBonds>(base, count, dt);
}

/// The law on lanes [0, count) (count a multiple of kWidth), on the widest vectors the processor has
/// (or on the baseline's, for the test that both give the scalar law's bits).
template <bool kDashpot, bool kEnergy, bool kBonds>
void lawOnLanes(Block& block, std::size_t count, double dt, bool allowAvx2) {
#if defined(__x86_64__)
    if (allowAvx2 && haveAvx2()) return lawOnLanesAvx2<kDashpot, kEnergy, kBonds>(block.data(), count, dt);
#endif
    lawOnLanesPortable<kDashpot, kEnergy, kBonds>(block.data(), count, dt);
}

} // namespace bdem::core::lanes

#pragma GCC diagnostic pop
