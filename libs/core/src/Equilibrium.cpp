// Equilibrium measures: the unbalanced-force ratios (per sphere and per particle) and the statistics
// of the contact network.
#include "bdem/core/Simulation.h"

#include <algorithm>
#include <cmath>
#include <map>

namespace bdem::core {

Vec3 Simulation::clumpUnbalancedForce(std::size_t c) const {
    Vec3 net = st_.clumpForce[c] + st_.clumpMass[c] * st_.settings.gravity + st_.clumpExternalForce[c];
    // across a mirror plane that cuts the clump the other part holds it: that component is no imbalance
    const unsigned cut = st_.clumpMirrorCut[c];
    for (int k = 0; k < 3; ++k)
        if ((cut | (cut >> 3)) & (1u << k)) net[k] = 0;
    return net;
}

double Simulation::unbalancedForceRatio() const {
    const Vec3 g = st_.settings.gravity;
    double unbalanced = 0;
    std::size_t bodies = 0;
    for (std::size_t s = 0; s < st_.radius.size(); ++s) {
        if (st_.clump[s] >= 0 || st_.dofs[s] == FixAll) continue;
        unbalanced += (st_.force[s] + st_.mass[s] * g).norm();
        ++bodies;
    }
    for (std::size_t c = 0; c < st_.clumpMass.size(); ++c) {
        if (st_.clumpDofs[c] == FixAll) continue;
        unbalanced += clumpUnbalancedForce(c).norm();
        ++bodies;
    }
    const ContactStatistics stats = contactStatistics();
    if (bodies == 0) return 0.0;
    if (stats.meanForce <= 0) return INFINITY;
    return unbalanced / static_cast<double>(bodies) / stats.meanForce;
}

double Simulation::particleUnbalancedForceRatio() const {
    const Vec3 g = st_.settings.gravity;
    // net force per particle: spheres of one group (a bonded cluster) together, others alone
    std::map<int, Vec3> groupForce;
    double unbalanced = 0;
    std::size_t bodies = 0;
    for (std::size_t s = 0; s < st_.radius.size(); ++s) {
        if (st_.clump[s] >= 0 || st_.dofs[s] == FixAll) continue;
        const Vec3 net = st_.force[s] + st_.mass[s] * g;
        if (st_.group[s] >= 0) {
            auto [it, added] = groupForce.try_emplace(st_.group[s], Vec3::Zero());
            it->second += net;
        } else {
            unbalanced += net.norm();
            ++bodies;
        }
    }
    for (const auto& [group, net] : groupForce) unbalanced += net.norm();
    bodies += groupForce.size();
    for (std::size_t c = 0; c < st_.clumpMass.size(); ++c) {
        if (st_.clumpDofs[c] == FixAll) continue;
        unbalanced += clumpUnbalancedForce(c).norm();
        ++bodies;
    }
    // mean force of contacts between particles (bonds and contacts inside one group excluded), and only
    // where a free body takes part: the forces among held bodies say nothing about the moving ones
    auto held = [&](std::size_t s) {
        return st_.clump[s] >= 0 ? st_.clumpDofs[st_.clump[s]] == FixAll : st_.dofs[s] == FixAll;
    };
    double total = 0;
    std::size_t count = 0;
    if (!st_.pairStart.empty())
        for (std::size_t i = 0; i < st_.radius.size(); ++i)
            for (int p = st_.pairStart[i]; p < st_.pairStart[i + 1]; ++p) {
                const int j = st_.pairJ[p];
                if (st_.pairBond[p] >= 0 || (st_.group[i] >= 0 && st_.group[i] == st_.group[j])) continue;
                if (held(i) && held(static_cast<std::size_t>(j))) continue;
                const double f = st_.pairForce[p].norm();
                if (f <= 0) continue;
                total += f;
                ++count;
            }
    // a contact with a mirror image is one of the full scene's; a sphere's with its own image is half
    double mirrorCount = 0;
    for (std::size_t k = 0; k < st_.mirrorI.size(); ++k) {
        const std::size_t i = static_cast<std::size_t>(st_.mirrorI[k]), j = static_cast<std::size_t>(st_.mirrorJ[k]);
        const double f = st_.mirrorForce[k].norm();
        if (f <= 0 || (held(i) && held(j))) continue;
        const double share = i == j ? 0.5 : 1.0;
        total += share * f;
        mirrorCount += share;
    }
    for (std::size_t s = 0; s + 1 < st_.wallStart.size(); ++s) {
        if (held(s)) continue;
        for (int k = st_.wallStart[s]; k < st_.wallStart[s + 1]; ++k) {
            const double f = st_.wallContactForce[k].norm();
            if (f <= 0) continue;
            total += f;
            ++count;
        }
    }
    if (bodies == 0) return 0.0;
    if (count == 0 && mirrorCount == 0) return INFINITY;
    return unbalanced / static_cast<double>(bodies) / (total / (static_cast<double>(count) + mirrorCount));
}

Vec3 Simulation::freeMassCentre(int exceptClump) const {
    Vec3 moment = Vec3::Zero();
    double mass = 0;
    for (std::size_t s = 0; s < st_.radius.size(); ++s) {
        if (st_.clump[s] >= 0 || st_.dofs[s] == FixAll) continue;
        moment += st_.mass[s] * st_.position[s];
        mass += st_.mass[s];
    }
    for (std::size_t c = 0; c < st_.clumpMass.size(); ++c) {
        if (st_.clumpDofs[c] == FixAll || static_cast<int>(c) == exceptClump) continue;
        moment += st_.clumpMass[c] * st_.clumpPosition[c];
        mass += st_.clumpMass[c];
    }
    return mass > 0 ? Vec3(moment / mass) : Vec3(Vec3::Zero());
}

ContactStatistics Simulation::contactStatistics() const {
    ContactStatistics stats;
    double total = 0;
    for (std::size_t p = 0; p < st_.pairForce.size(); ++p) {
        const double f = st_.pairForce[p].norm();
        if (f <= 0) continue;
        ++stats.sphereContacts;
        total += f;
        stats.maxForce = std::max(stats.maxForce, f);
    }
    for (const Vec3& force : st_.wallContactForce) {
        const double f = force.norm();
        if (f <= 0) continue;
        ++stats.wallContacts;
        total += f;
        stats.maxForce = std::max(stats.maxForce, f);
    }
    double mirrorCount = 0;
    for (std::size_t k = 0; k < st_.mirrorI.size(); ++k) {
        const double f = st_.mirrorForce[k].norm();
        if (f <= 0) continue;
        const double share = st_.mirrorI[k] == st_.mirrorJ[k] ? 0.5 : 1.0;
        ++stats.mirrorContacts;
        total += share * f;
        mirrorCount += share;
        stats.maxForce = std::max(stats.maxForce, f);
    }
    for (const Bond& bond : st_.bonds) stats.intactBonds += bond.state == BondState::Intact;
    const double count = static_cast<double>(stats.sphereContacts + stats.wallContacts) + mirrorCount;
    stats.meanForce = count > 0 ? total / count : 0.0;
    return stats;
}

} // namespace bdem::core
