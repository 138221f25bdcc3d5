#pragma once
// Small scene builders shared by the engine tests. Random numbers come from raw mt19937_64 bits so that
// scenes are the same with every standard library.

#include "bdem/core/Simulation.h"

#include <cstdint>
#include <random>
#include <vector>

namespace bdem::test {

using core::Vec3;

/// Uniform double in [lo, hi) from raw generator bits.
inline double uniform(std::mt19937_64& rng, double lo, double hi) {
    return lo + (hi - lo) * static_cast<double>(rng() >> 11) * (1.0 / 9007199254740992.0);
}

inline core::Material material(double kn, double ks, double mu, double density = 2600.0, double restitution = 1.0) {
    core::Material m;
    m.name = "test";
    m.normalStiffness = kn;
    m.shearStiffness = ks;
    m.friction = mu;
    m.density = density;
    m.normalRestitution = restitution;
    return m;
}

inline core::WallMaterial wallMaterial(double kn, double ks, double mu, double restitution = 1.0) {
    core::WallMaterial w;
    w.name = "testWall";
    w.normalStiffness = kn;
    w.shearStiffness = ks;
    w.friction = mu;
    w.normalRestitution = restitution;
    return w;
}

inline core::Settings settings(Vec3 gravity = Vec3::Zero(), double alpha = 0.0, int threads = 1) {
    core::Settings s;
    s.gravity = gravity;
    s.localDamping = alpha;
    s.threads = threads;
    s.stiffnessConvention = core::StiffnessConvention::PerContact;
    return s;
}

/// The six walls of the box [lo, hi].
inline void addBox(core::Simulation& sim, const Vec3& lo, const Vec3& hi, const core::WallMaterial& wall) {
    for (int d = 0; d < 3; ++d) {
        Vec3 normal = Vec3::Zero();
        normal[d] = 1.0;
        sim.addPlane("low" + std::to_string(d), lo, normal, wall);
        sim.addPlane("high" + std::to_string(d), hi, -normal, wall);
    }
}

/// Spheres on a jittered cubic lattice of n^3 sites with spacing `spacing`, radii uniform in
/// [rMin, rMax], random velocities up to `speed`, starting at `origin`. No two overlap when
/// 2 rMax + 2 jitter < spacing. Returns the first sphere index.
inline int addLattice(core::Simulation& sim, int material, int nx, int ny, int nz, const Vec3& origin,
                      double spacing, double rMin, double rMax, double jitter, double speed, std::uint64_t seed) {
    std::mt19937_64 rng(seed);
    int first = -1;
    for (int k = 0; k < nz; ++k)
        for (int j = 0; j < ny; ++j)
            for (int i = 0; i < nx; ++i) {
                const Vec3 site = origin + spacing * Vec3(i, j, k);
                const Vec3 offset(uniform(rng, -jitter, jitter), uniform(rng, -jitter, jitter),
                                  uniform(rng, -jitter, jitter));
                const Vec3 velocity(uniform(rng, -speed, speed), uniform(rng, -speed, speed),
                                    uniform(rng, -speed, speed));
                const int s = sim.addSphere(site + offset, uniform(rng, rMin, rMax), material, velocity);
                if (first < 0) first = s;
            }
    return first;
}

/// A sphere on an unbreakable bond of contact stiffness k to a fixed anchor sphere, started at
/// `velocity`: a one-body oscillator whose critical step the engine computes exactly. Returns the mover.
inline int addBondedOscillator(core::Simulation& sim, double k, double r, const Vec3& velocity) {
    const int m = sim.addMaterial(material(k, k, 0.5));
    const int anchor = sim.addSphere(Vec3::Zero(), r, m);
    const int mover = sim.addSphere(Vec3(2 * r, 0, 0), r, m, velocity);
    sim.setSphereDofs(anchor, core::FixAll);
    sim.addBond(anchor, mover, core::BondStrength{1e30, 1e30});
    return mover;
}


/// A scene that uses every engine feature at once: bonds that break, friction, dashpots, damping,
/// plane and mesh walls and a clump. Returns the clump index; the time step is left to the caller.
inline int buildEveryFeatureScene(core::Simulation& sim, int threads) {
    core::Settings s = settings(Vec3(0, 0, -9.81), 0.1, threads);
    sim.setSettings(s);
    const double k = 1e6;
    const int m = sim.addMaterial(material(k, k, 0.5, 2600, 0.6));
    addBox(sim, Vec3(-0.02, -0.02, -0.02), Vec3(0.2, 0.2, 0.5), wallMaterial(k, k, 0.4, 0.6));
    // a sloping mesh facet pair across the floor
    sim.addMesh("ramp", {{Vec3(-0.02, -0.02, 0.0), Vec3(0.2, -0.02, 0.03), Vec3(0.2, 0.2, 0.03)},
                         {Vec3(-0.02, -0.02, 0.0), Vec3(0.2, 0.2, 0.03), Vec3(-0.02, 0.2, 0.0)}},
                wallMaterial(k, k, 0.4, 0.6));
    addLattice(sim, m, 6, 6, 5, Vec3(0.01, 0.01, 0.05), 0.03, 0.008, 0.011, 0.002, 0.3, 5);
    // bonded dumbbells that will hit the floor hard enough to break some bonds
    std::mt19937_64 rng(9);
    for (int d = 0; d < 20; ++d) {
        const Vec3 c(uniform(rng, 0.02, 0.16), uniform(rng, 0.02, 0.16), 0.25 + 0.012 * d);
        const int a = sim.addSphere(c, 0.005, m, Vec3(0, 0, -1.0));
        const int b = sim.addSphere(c + Vec3(0.01, 0, 0), 0.005, m, Vec3(0, 0, -1.0), 100 + d);
        sim.addBond(a, b, core::BondStrength{0.5, 0.5});
    }
    const int clump = sim.addClump({Vec3(0.05, 0.1, 0.45), Vec3(0.08, 0.1, 0.45), Vec3(0.11, 0.1, 0.46)},
                                   {0.012, 0.012, 0.01}, m);
    return clump;
}

} // namespace bdem::test
