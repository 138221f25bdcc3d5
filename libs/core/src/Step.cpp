// One time step: contact forces per pair (the row's owner computes and stores the pair force, sums its
// row and adds the reactions to its partners' sums), the halo pairs between blocks, mirror pairs,
// central-difference integration, clumps, walls. See Simulation.h for the determinism argument.
#include "Geometry.h"
#include "Distribution.h"
#include "LawLanes.h"
#include "bdem/base/Error.h"
#include "bdem/base/Progress.h"
#include "bdem/core/ContactForces.h"
#include "bdem/core/Damping.h"
#include "bdem/core/Rotation.h"
#include "bdem/core/Simulation.h"

#include <omp.h>

#include <algorithm>
#include <bit>
#include <chrono>
#include <cmath>

namespace bdem::core {

namespace {

struct EnergyTally {
    double friction = 0, dashpot = 0, bondBreak = 0;
};

// The vector kernel works through a thread's rows in chunks of about this many candidate pairs: enough
// to fill the lanes and amortise a chunk's four passes. A full chunk's lanes take about 34 KB (44 doubles
// a lane), a little more than the first-level cache of the machines measured (32 KB), so the passes
// read them from the second level in order. 48, 192 and 384 ran within a few per cent of it (doc/engine.md):
// the passes stream, so where the lanes sit hardly matters.
constexpr int kChunkCandidates = 96;
// Per thread, reused from step to step: OpenMP keeps its threads, so the buffers are allocated once.
struct LaneScratch {
    lanes::Block block;
    std::vector<std::int32_t> lanePair, laneRow; ///< per lane: its pair and the pair's row
};
thread_local LaneScratch laneScratch;

/// An unbonded contact from the law's parts: shear increment, Coulomb cap, dashpots. `shear` is the
/// stored spring force (updated), `shearTotal` the shear force with the dashpot; returns the force on i.
template <bool kDashpot, bool kEnergy>
[[gnu::always_inline]] inline Vec3 slidingContact(const Vec3& n, double overlap, const Vec3& vRel, double spin,
                                                  const ContactLaw& law, double rootEffectiveMass, double dt, Vec3& shear,
                                                  Vec3& shearTotal, EnergyTally& tally) {
    const double vn = vRel.dot(n);
    const Vec3 vt = vRel - vn * n;
    contact::rotateShearIntoPlane(shear, n, spin, dt);
    contact::addShearIncrement(shear, law.ks, dt, vt);
    double normal = contact::normalSpring(law.kn, overlap);
    const double limit = law.mu * normal;
    const double before = contact::coulombCap(shear, limit);
    if constexpr (kEnergy)
        if (before >= 0) tally.friction += contact::slipWork(before, limit, law.ks);
    shearTotal = shear;
    if constexpr (kDashpot) {
        const contact::Viscous viscous = contact::dashpots(law, rootEffectiveMass, vn, vt);
        normal -= viscous.normal;
        shearTotal += viscous.shear;
        if constexpr (kEnergy) tally.dashpot += viscous.power * dt;
    }
    return contact::contactForce(normal, shearTotal, n);
}

} // namespace

inline void Simulation::addReactionTo(std::size_t j, int p) {
    if (rowWritten_[j]) {
        st_.force[j] -= st_.pairForce[p];
        st_.torque[j] += st_.pairTorqueJ[p];
        return;
    }
    // +0 - f, as the sum of a row that wrote zero would be
    st_.force[j] = Vec3::Zero() - st_.pairForce[p];
    st_.torque[j] = Vec3::Zero() + st_.pairTorqueJ[p];
    rowWritten_[j] = 1;
}

template <bool kBonds, bool kDashpot, bool kEnergy>
void Simulation::computePairForces() {
    const std::size_t materialCount = st_.materials.size();
    const double dt = st_.timeStep;
    const double maxOverlap = st_.settings.maxOverlapRatio;
    const int threads = st_.settings.threads;
    alarms_.assign(static_cast<std::size_t>(threads), OverlapAlarm{});
    std::vector<std::vector<BondBreak>> threadBreaks(kBonds ? threads : 0);
    // periodic axis: a pair's image shift (null without one, and the branch on it is free)
    const double* pairShift = pairShift_.empty() ? nullptr : pairShift_.data();
    // a unit vector, not an index: indexing d by a runtime axis would keep it out of registers
    const Vec3 periodicUnit = st_.settings.periodic() ? Vec3(Vec3::Unit(st_.settings.periodicAxis)) : Vec3(Vec3::Zero());
    const bool vectorLaw = vectorKernel_;
    rowWritten_.resize(st_.radius.size()); // sized when the scene was made ready: a no-op
    // held spheres among held spheres: their rows stay as they are where their forces stand, those
    // carried over the last rebuild (2) from its first pass, the others (1) from the second (the rebuild
    // zeroed the pair forces that the first pass writes again)
    const std::uint8_t* const still = still_.empty() ? nullptr : still_.data();
    // (not under -parallel: frozen_ may stand from a serial call before, and a process steps only its block)
    const std::uint8_t* const frozenFlags = !frozen_.empty() && !dist_ ? frozen_.data() : nullptr;
    const std::uint8_t skipFrom = frozenFlags ? (frozenPairsEvaluated_ ? 1 : 2) : 0;
    frozenSkipFromThisStep_ = skipFrom;
    frozenPairsEvaluated_ = true;
    const auto frozenNow = [frozenFlags, skipFrom](std::size_t i) { return frozenFlags && frozenFlags[i] >= skipFrom; };

#pragma omp parallel num_threads(threads)
    {
        const int t = omp_get_thread_num();
        OverlapAlarm alarm;
        // one sphere's row: its own motion, and what its pairs and walls add up to in pair order
        struct Row {
            std::size_t i;
            Vec3 xi, vi, wi;
            double ri, rootMi;
            const ContactLaw* lawRow;
            Vec3 fi, ti;
            EnergyTally tally;
        };
        const auto beginRow = [&](std::size_t i) {
            return Row{i,
                       st_.position[i],
                       st_.velocity[i],
                       st_.spin[i],
                       st_.radius[i],
                       kDashpot ? std::sqrt(st_.mass[i]) : 0.0,
                       &pairLaw_[static_cast<std::size_t>(st_.material[i]) * materialCount],
                       Vec3::Zero(),
                       Vec3::Zero(),
                       EnergyTally{}};
        };
        // Pair p of the row by the scalar law: every pair without the vector law, and with it the pairs
        // it leaves out (a contact that opens, a bond that breaks).
        const auto scalarPair = [&](Row& row, int p) {
            const std::int32_t j = st_.pairJ[p];
            Vec3 d = st_.position[j] - row.xi;
            if (pairShift) d -= pairShift[p] * periodicUnit;
            const double dist2 = d.squaredNorm();
            const double rj = st_.radius[j];
            const double reach = row.ri + rj;
            // Two held spheres at rest: their shear spring cannot change, so it is read and not written
            // back (the projection into the contact plane and the Coulomb cap, applied again to the
            // stored value, could move its last bits), and nothing slips or damps there. That makes the
            // pair's pass repeat itself exactly, so that a step may skip it (frozen_).
            const bool resting = still && still[row.i] && still[j];
            Vec3 restingShear;
            Vec3& shear = resting ? (restingShear = st_.pairShear[p]) : st_.pairShear[p];
            EnergyTally restingTally;
            EnergyTally& slipTally = resting ? restingTally : row.tally;
            std::int32_t& bondIndex = st_.pairBond[p];
            std::int32_t& touching = st_.pairTouching[p];
            const bool bonded = kBonds && bondIndex >= 0;
            // the contact opened (or stays open): its shear spring lets go of what it held
            const auto open = [&] {
                touching = 0;
                shear.setZero();
                st_.pairShear[p].setZero();
                st_.pairForce[p].setZero();
                st_.pairTorqueJ[p].setZero();
            };
            if (!bonded && dist2 >= reach * reach) {
                if (touching) {
                    if constexpr (kEnergy) row.tally.friction += contact::shearSpringEnergy(shear, row.lawRow[st_.material[j]].ks);
                    open();
                }
                return;
            }
            touching = 1;
            const double dist = std::sqrt(dist2);
            const Vec3 nrm = d * (1.0 / dist);
            const double overlap = reach - dist;
            if (overlap > maxOverlap * std::min(row.ri, rj) && overlap / std::min(row.ri, rj) > alarm.ratio)
                alarm = OverlapAlarm{static_cast<int>(row.i), j, overlap / std::min(row.ri, rj)};
            const double ai = row.ri - 0.5 * overlap, aj = rj - 0.5 * overlap;
            const Vec3 vRel = (st_.velocity[j] - st_.spin[j].cross(aj * nrm)) - (row.vi + row.wi.cross(ai * nrm));
            const double spin = 0.5 * (row.wi + st_.spin[j]).dot(nrm);
            const ContactLaw& law = row.lawRow[st_.material[j]];
            Vec3 f, shearTotal;
            if (!bonded) {
                f = slidingContact<kDashpot, kEnergy>(nrm, overlap, vRel, spin, law, st_.pairRootEffectiveMass[p], dt,
                                                      shear, shearTotal, slipTally);
            } else {
                // Contact bond: no slip, carries tension, breaks in tension or shear.
                const double vn = vRel.dot(nrm);
                const Vec3 vt = vRel - vn * nrm;
                contact::rotateShearIntoPlane(shear, nrm, spin, dt);
                contact::addShearIncrement(shear, law.ks, dt, vt);
                double normal = contact::normalSpring(law.kn, overlap);
                Bond& bond = st_.bonds[bondIndex];
                const double shearMagnitude = shear.norm();
                const contact::BondFate fate = contact::bondFate(normal, shearMagnitude, bond.strength);
                if (fate != contact::BondFate::Holds) {
                    BondBreak record;
                    record.time = st_.time;
                    record.step = st_.steps;
                    record.bond = bondIndex;
                    record.sphereI = static_cast<std::int32_t>(row.i);
                    record.sphereJ = j;
                    record.group = st_.group[row.i];
                    record.mode = fate == contact::BondFate::BreaksInTension ? BondState::BrokenTension
                                                                             : BondState::BrokenShear;
                    record.position = row.xi + ai * nrm;
                    record.normalForce = normal;
                    record.shearForce = shearMagnitude;
                    threadBreaks[t].push_back(record);
                    bond.state = record.mode;
                    bondIndex = -1;
                    if (fate == contact::BondFate::BreaksInTension || overlap <= 0) {
                        if constexpr (kEnergy)
                            row.tally.bondBreak +=
                                contact::normalSpringEnergy(law.kn, overlap) + contact::shearSpringEnergy(shear, law.ks);
                        open();
                        return;
                    }
                    // Broken in shear while in compression: from now on an ordinary frictional contact,
                    // and the spring energy above the Coulomb limit is released with the bond.
                    const double limit = law.mu * normal;
                    const double before = contact::coulombCap(shear, limit);
                    if constexpr (kEnergy)
                        if (before >= 0 && law.ks > 0) row.tally.bondBreak += 0.5 * (before * before - limit * limit) / law.ks;
                }
                shearTotal = shear;
                if constexpr (kDashpot) {
                    const contact::Viscous viscous = contact::dashpots(law, st_.pairRootEffectiveMass[p], vn, vt);
                    normal -= viscous.normal;
                    shearTotal += viscous.shear;
                    if constexpr (kEnergy) row.tally.dashpot += viscous.power * dt;
                }
                f = contact::contactForce(normal, shearTotal, nrm);
            }
            const Vec3 moment = nrm.cross(shearTotal);
            row.fi += f;
            contact::addScaled(row.ti, ai, moment);
            st_.pairForce[p] = f;
            st_.pairTorqueJ[p] = aj * moment;
        };
        const auto endRow = [&](Row& row) {
            // walls: the wall is body j with infinite mass
            const Vec3 xiWall = wallSidePosition(row.i, row.xi);
            for (int k = st_.wallStart[row.i]; k < st_.wallStart[row.i + 1]; ++k) {
                const std::int32_t contactWall = st_.wallContactWall[k];
                Vec3& contactShear = st_.wallContactShear[k];
                Vec3& contactForce = st_.wallContactForce[k];
                const Wall& wall = st_.walls[contactWall];
                const detail::WallGeometry geometry = detail::wallContactGeometry(wall, st_.wallContactFacet[k], xiWall);
                const Vec3 nrm = geometry.normal;
                const double dist = geometry.distance;
                const double overlap = row.ri - dist;
                const ContactLaw& law = wallLaw_[static_cast<std::size_t>(contactWall) * materialCount + st_.material[row.i]];
                const int shadow = overlap > 0 && wall.kind == WallKind::Mesh ? meshRowShadow(row.i, k, xiWall) : -1;
                if (shadow >= 0 && st_.wallContactShear[shadow].squaredNorm() == 0) {
                    // the sphere has moved on to a neighbouring facet: its shear history goes with it
                    st_.wallContactShear[shadow] = contactShear;
                    contactShear.setZero();
                    contactForce.setZero();
                    continue;
                }
                if (overlap <= 0 || shadow >= 0) {
                    if constexpr (kEnergy) row.tally.friction += contact::shearSpringEnergy(contactShear, law.ks);
                    contactShear.setZero();
                    contactForce.setZero();
                    continue;
                }
                if (wall.kind == WallKind::Mesh && contactShear.squaredNorm() == 0)
                    // a row after this one may hold the history of the facet the sphere has just left
                    for (int o = k + 1; o < st_.wallStart[row.i + 1] && st_.wallContactWall[o] == contactWall; ++o)
                        if (st_.wallContactShear[o].squaredNorm() > 0 && meshRowShadow(row.i, o, xiWall) == k) {
                            contactShear = st_.wallContactShear[o];
                            st_.wallContactShear[o].setZero();
                            break;
                        }
                if (overlap > maxOverlap * row.ri && overlap / row.ri > alarm.ratio)
                    alarm = OverlapAlarm{static_cast<int>(row.i), -(contactWall + 1), overlap / row.ri};
                const Vec3 vRel = wall.velocity - (row.vi + row.wi.cross(dist * nrm));
                Vec3 shearTotal;
                const Vec3 f = slidingContact<kDashpot, kEnergy>(nrm, overlap, vRel, 0.0, law, row.rootMi, dt,
                                                                    contactShear, shearTotal, row.tally);
                row.fi += f;
                contact::addScaled(row.ti, dist, nrm.cross(shearTotal));
                contactForce = f;
            }
            st_.force[row.i] = row.fi;
            st_.torque[row.i] = row.ti;
            rowWritten_[row.i] = 1;
            if constexpr (kEnergy) {
                st_.accFriction[row.i] += row.tally.friction;
                st_.accDashpot[row.i] += row.tally.dashpot;
                st_.accBondBreak[row.i] += row.tally.bondBreak;
            }
        };

        std::size_t blockEnd = 0; // the end of the block being passed
        // Pair p's reaction on its partner j > i, if j is in this block (whose rows after i are passed
        // already): a partner's sum takes them in decreasing i, as in one serial pass. The partners lie
        // near i in space order, so their sums are in cache. A pair that does not touch holds +0, which
        // would leave the sum as it is, and is skipped; a held partner keeps its sum as it stands.
        const auto addReaction = [&](int p) {
            const auto j = static_cast<std::size_t>(st_.pairJ[p]);
            if (j >= blockEnd || !st_.pairTouching[p] || frozenNow(j)) return;
            addReactionTo(j, p);
        };
        // a row without lanes: only its walls can add anything (its partners' reactions come after it,
        // and a row that writes nothing starts from zero when one does); a held row's pairs keep their
        // forces, which its partners take as before
        const auto rowWithoutLanes = [&](std::size_t i) {
            if (frozenNow(i)) {
                for (int p = st_.pairStart[i]; p < st_.pairStart[i + 1]; ++p) addReaction(p);
                return;
            }
            if (st_.wallStart[i] == st_.wallStart[i + 1]) {
                rowWritten_[i] = 0;
                return;
            }
            Row row = beginRow(i);
            endRow(row);
        };

        // Blocks, not threads, own the rows: should the runtime give fewer threads than asked, one thread
        // passes several blocks, and each block's halo is still the one collected for it. The rows, and
        // the chunks' rows, go downwards, a row's few pairs upwards: so the pair columns are read in one
        // direction line by line, which the memory prefetchers follow (chunks passed downwards but each
        // chunk's rows upwards ran 0.8x as fast on the 20k bed).
        const auto blocks = static_cast<std::ptrdiff_t>(forceSplit_.size() - 1);
#pragma omp for schedule(static, 1)
        for (std::ptrdiff_t block = 0; block < blocks; ++block) {
            const std::size_t rowBegin = forceSplit_[block], rowEnd = forceSplit_[block + 1];
            blockEnd = rowEnd;
            if (!vectorLaw) {
                for (std::size_t i = rowEnd; i-- > rowBegin;) {
                    if (st_.pairStart[i] == st_.pairStart[i + 1] || frozenNow(i)) {
                        rowWithoutLanes(i);
                        continue;
                    }
                    Row row = beginRow(i);
                    for (int p = st_.pairStart[i]; p < st_.pairStart[i + 1]; ++p) {
                        scalarPair(row, p);
                        addReaction(p);
                    }
                    endRow(row);
                }
            } else {
                LaneScratch& scratch = laneScratch;
                for (std::size_t chunkEnd = rowEnd; chunkEnd > rowBegin;) {
                    // a chunk of whole rows, of about kChunkCandidates candidate pairs, from the block's end down
                    const int lastPair = st_.pairStart[chunkEnd];
                    std::size_t chunkBegin = chunkEnd - 1;
                    while (chunkBegin > rowBegin && lastPair - st_.pairStart[chunkBegin - 1] <= kChunkCandidates) --chunkBegin;
                    const int firstPair = st_.pairStart[chunkBegin];
                    const std::size_t candidates = static_cast<std::size_t>(lastPair - firstPair);
                    scratch.block.reserve(candidates + lanes::kWidth);
                    scratch.lanePair.resize(candidates + lanes::kWidth);
                    scratch.laneRow.resize(candidates + lanes::kWidth);
                    // 1. a lane for each candidate that touches, is bonded or touched until now, chosen without
                    // a branch (whether a candidate touches is a coin toss to the branch predictor)
                    std::size_t used = 0;
                    for (std::size_t i = chunkEnd; i-- > chunkBegin;) {
                        if (frozenNow(i)) continue;
                        const Vec3 xi = st_.position[i];
                        const double ri = st_.radius[i];
                        for (int p = st_.pairStart[i]; p < st_.pairStart[i + 1]; ++p) {
                            const std::int32_t j = st_.pairJ[p];
                            Vec3 d = st_.position[j] - xi;
                            if (pairShift) d -= pairShift[p] * periodicUnit;
                            const double reach = ri + st_.radius[j];
                            const bool bonded = kBonds && st_.pairBond[p] >= 0;
                            scratch.lanePair[used] = p;
                            scratch.laneRow[used] = static_cast<std::int32_t>(i);
                            used += static_cast<std::size_t>(bonded | (d.squaredNorm() < reach * reach) | (st_.pairTouching[p] != 0));
                        }
                    }
                    // 2. the lanes' inputs, exactly as the scalar law reads them
                    for (std::size_t k = 0; k < used; ++k) {
                        const int p = scratch.lanePair[k];
                        const std::size_t i = static_cast<std::size_t>(scratch.laneRow[k]);
                        const std::int32_t j = st_.pairJ[p];
                        Vec3 d = st_.position[j] - st_.position[i];
                        if (pairShift) d -= pairShift[p] * periodicUnit;
                        const Vec3 vi = st_.velocity[i], wi = st_.spin[i], vj = st_.velocity[j], wj = st_.spin[j];
                        const Vec3 shear = st_.pairShear[p];
                        const ContactLaw& law = pairLaw_[static_cast<std::size_t>(st_.material[i]) * materialCount + st_.material[j]];
                        double* const lane = scratch.block.lane(k);
                        const auto put = [lane](lanes::Field f, double value) { lane[f * lanes::kWidth] = value; };
                        using namespace lanes;
                        put(Dx, d.x()), put(Dy, d.y()), put(Dz, d.z()), put(Dist2, d.squaredNorm());
                        put(Ri, st_.radius[i]), put(Rj, st_.radius[j]);
                        put(Vix, vi.x()), put(Viy, vi.y()), put(Viz, vi.z());
                        put(Wix, wi.x()), put(Wiy, wi.y()), put(Wiz, wi.z());
                        put(Vjx, vj.x()), put(Vjy, vj.y()), put(Vjz, vj.z());
                        put(Wjx, wj.x()), put(Wjy, wj.y()), put(Wjz, wj.z());
                        put(Sx, shear.x()), put(Sy, shear.y()), put(Sz, shear.z());
                        put(Kn, law.kn), put(Ks, law.ks), put(Mu, law.mu);
                        if constexpr (kDashpot) {
                            put(DashpotNormal, law.dashpotNormal), put(DashpotShear, law.dashpotShear);
                            put(RootEffectiveMass, st_.pairRootEffectiveMass[p]);
                        }
                        if constexpr (kBonds) put(Bonded, st_.pairBond[p] >= 0 ? 1.0 : 0.0);
                    }
                    // the last pack is filled up with copies of the first lane, whose results nobody reads
                    const std::size_t packed = (used + lanes::kWidth - 1) / lanes::kWidth * lanes::kWidth;
                    for (std::size_t k = used; k < packed; ++k)
                        for (int f = 0; f < lanes::FieldCount; ++f) scratch.block.lane(k)[f * lanes::kWidth] = scratch.block.lane(0)[f * lanes::kWidth];
                    // 3. the law on all lanes at once
                    lanes::lawOnLanes<kDashpot, kEnergy, kBonds>(scratch.block, packed, dt, avx2Kernel_);
                    // 4. each row (in decreasing order) takes its lanes' results in pair order, as the scalar
                    // kernel adds them, and adds their reactions to its partners; the lanes of a contact that opens
                    // or a bond that breaks go to the scalar law instead
                    std::size_t next = chunkEnd; // the rows from here up are begun
                    Row row{};
                    for (std::size_t k = 0; k < used; ++k) {
                        const std::size_t i = static_cast<std::size_t>(scratch.laneRow[k]);
                        if (i < next) {
                            if (next < chunkEnd) endRow(row);
                            while (next > i + 1) rowWithoutLanes(--next);
                            row = beginRow(--next);
                        }
                        const int p = scratch.lanePair[k];
                        const std::int32_t j = st_.pairJ[p];
                        const double* const lane = scratch.block.lane(k);
                        const auto get = [lane](lanes::Field f) { return lane[f * lanes::kWidth]; };
                        using namespace lanes;
                        const double reach = row.ri + st_.radius[j];
                        const bool bonded = kBonds && st_.pairBond[p] >= 0;
                        if (!bonded && !(get(Dist2) < reach * reach)) {
                            scalarPair(row, p);
                            addReaction(p);
                            continue;
                        }
                        if constexpr (kBonds) {
                            // a bond that breaks this step: the scalar law records it from the state as it was
                            if (bonded && contact::bondFate(get(Normal), get(ShearMagnitude), st_.bonds[st_.pairBond[p]].strength) !=
                                              contact::BondFate::Holds) {
                                scalarPair(row, p);
                                addReaction(p);
                                continue;
                            }
                        }
                        const double overlap = get(Overlap), smaller = std::min(row.ri, st_.radius[j]);
                        if (overlap > maxOverlap * smaller && overlap / smaller > alarm.ratio)
                            alarm = OverlapAlarm{static_cast<int>(i), j, overlap / smaller};
                        st_.pairTouching[p] = 1;
                        // held spheres at rest: their spring as it was, and no slip (as in scalarPair)
                        const bool resting = still && still[i] && still[j];
                        if (!resting) st_.pairShear[p] = Vec3(get(Sx), get(Sy), get(Sz));
                        const Vec3 f(get(Fx), get(Fy), get(Fz));
                        st_.pairForce[p] = f;
                        st_.pairTorqueJ[p] = Vec3(get(TjX), get(TjY), get(TjZ));
                        row.fi += f;
                        row.ti[0] += get(TiX);
                        row.ti[1] += get(TiY);
                        row.ti[2] += get(TiZ);
                        if (kEnergy && !resting) {
                            if (get(Capped) != 0) row.tally.friction += get(SlipWork);
                            if constexpr (kDashpot) row.tally.dashpot += get(DashpotWork);
                        }
                        addReaction(p);
                    }
                    if (next < chunkEnd) endRow(row);
                    while (next > chunkBegin) rowWithoutLanes(--next);
                    chunkEnd = chunkBegin;
                }
            }
        }
        alarms_[t] = alarm;
        // under -parallel the halos wait for the other processes' pair forces (advance)
        if (!dist_) {
#pragma omp for schedule(static, 1)
            for (std::ptrdiff_t block = 0; block < blocks; ++block) addHaloReactions(static_cast<std::size_t>(block));
        }
    }
    if constexpr (kBonds) {
        std::vector<BondBreak> fresh;
        for (auto& list : threadBreaks) fresh.insert(fresh.end(), list.begin(), list.end());
        // Sorting by bond index gives one order whatever the thread count.
        std::sort(fresh.begin(), fresh.end(), [](const BondBreak& a, const BondBreak& b) { return a.bond < b.bond; });
        for (const BondBreak& record : fresh) {
            (record.mode == BondState::BrokenTension ? brokenTension_ : brokenShear_)++;
            st_.breaks.push_back(record);
        }
    }
}

template <bool kDashpot, bool kEnergy>
void Simulation::computeMirrorForces() {
    // Pair (i, image of j): i takes the force f, and j the mirror of what the image takes, -R f (the
    // full scene's pair (image of i, j) is this one's mirror). A sphere and its own image are one
    // contact across the plane, of which the model holds half: its energy and losses count half.
    const std::size_t materialCount = st_.materials.size();
    const double dt = st_.timeStep;
    const double maxOverlap = st_.settings.maxOverlapRatio;
    OverlapAlarm& alarm = alarms_.front();
    // a sphere whose row wrote nothing this step (no pair, no wall) starts from zero here
    // Shared by several processes, every process computes every mirror pair (they are few) and each
    // adds the forces to its own spheres only, in the same pair order.
    const auto own = [&](std::size_t s) { return !dist_ || dist_->owns(s); };
    const auto takeOverRow = [&](std::size_t s) {
        if (rowWritten_[s]) return;
        st_.force[s].setZero();
        st_.torque[s].setZero();
        rowWritten_[s] = 1;
    };
    for (std::size_t k = 0; k < st_.mirrorI.size(); ++k) {
        const std::int32_t i = st_.mirrorI[k], j = st_.mirrorJ[k];
        const MirrorImage image(st_.settings, st_.mirrorImage[k]);
        const bool self = i == j;
        const double share = self ? 0.5 : 1.0;
        const Vec3 xi = st_.position[i], vi = st_.velocity[i], wi = st_.spin[i];
        const Vec3 vj = image.vector(st_.velocity[j]), wj = image.pseudoVector(st_.spin[j]);
        const Vec3 d = nearestImage(image.point(st_.position[j]) - xi);
        const double ri = st_.radius[i], rj = st_.radius[j];
        const double reach = ri + rj;
        const double dist2 = d.squaredNorm();
        const ContactLaw& law = pairLaw_[static_cast<std::size_t>(st_.material[i]) * materialCount + st_.material[j]];
        Vec3& shear = st_.mirrorShear[k];
        EnergyTally tally;
        if (dist2 >= reach * reach) {
            if (st_.mirrorTouching[k]) {
                if constexpr (kEnergy) st_.accFriction[i] += share * contact::shearSpringEnergy(shear, law.ks);
                st_.mirrorTouching[k] = 0;
                shear.setZero();
                st_.mirrorForce[k].setZero();
            }
            continue;
        }
        st_.mirrorTouching[k] = 1;
        const double dist = std::sqrt(dist2);
        const Vec3 nrm = d * (1.0 / dist);
        const double overlap = reach - dist;
        if (overlap > maxOverlap * std::min(ri, rj) && overlap / std::min(ri, rj) > alarm.ratio)
            alarm = OverlapAlarm{i, j, overlap / std::min(ri, rj)};
        const double ai = ri - 0.5 * overlap, aj = rj - 0.5 * overlap;
        const Vec3 vRel = (vj - wj.cross(aj * nrm)) - (vi + wi.cross(ai * nrm));
        const double spin = 0.5 * (wi + wj).dot(nrm);
        const double rootEffectiveMass =
            kDashpot ? std::sqrt(st_.mass[i] * st_.mass[j] / (st_.mass[i] + st_.mass[j])) : 0.0;
        Vec3 shearTotal;
        const Vec3 f = slidingContact<kDashpot, kEnergy>(nrm, overlap, vRel, spin, law, rootEffectiveMass, dt, shear,
                                                          shearTotal, tally);
        const Vec3 moment = nrm.cross(shearTotal);
        if (own(static_cast<std::size_t>(i))) {
            takeOverRow(static_cast<std::size_t>(i));
            st_.force[i] += f;
            contact::addScaled(st_.torque[i], ai, moment);
        }
        if (!self && own(static_cast<std::size_t>(j))) {
            takeOverRow(static_cast<std::size_t>(j));
            st_.force[j] -= image.vector(f);
            st_.torque[j] += image.pseudoVector(aj * moment);
        }
        st_.mirrorForce[k] = f;
        if (!own(static_cast<std::size_t>(i))) continue;
        if constexpr (kEnergy) {
            st_.accFriction[i] += share * tally.friction;
            st_.accDashpot[i] += share * tally.dashpot;
        }
    }
}

void Simulation::addHaloReactions(std::size_t block) {
    const std::uint8_t* const frozen = frozenSkipFromThisStep_ ? frozen_.data() : nullptr;
    const std::uint8_t skipFrom = frozenSkipFromThisStep_;
    // Decreasing pair order is decreasing i for each sphere, after the block's own rows (all later ones).
    // Under -parallel another process's pair brings its force but not its touching flag, so every halo
    // pair is added: one that does not touch adds +0, which leaves a sum as it is (a sum that starts from
    // +0 never holds -0).
    for (std::int32_t h = haloStart_[block + 1]; h-- > haloStart_[block];) {
        const std::int32_t p = haloPair_[h];
        const std::int32_t j = st_.pairJ[p];
        if (frozen && frozen[j] >= skipFrom) continue;
        addReactionTo(static_cast<std::size_t>(j), p);
    }
}

void Simulation::gatherAndIntegrate(bool keepPrevious) {
    const double dt = st_.timeStep;
    const double alpha = st_.settings.localDamping;
    const Vec3 g = st_.settings.gravity;
    const double halfSkin2 = 0.25 * st_.skin * st_.skin;
    const bool energyOn = st_.settings.trackEnergy;
    const std::pair<Vec3, Vec3> box = guardBox();
    const Vec3 domainMin = box.first, domainMax = box.second;
    const bool bounded = (domainMin.array() > -INFINITY).any() || (domainMax.array() < INFINITY).any();
    bool rebuild = false, broken = false;
    const std::uint8_t* const frozen = frozenSkipFromThisStep_ ? frozen_.data() : nullptr;
    const std::uint8_t skipFrom = frozenSkipFromThisStep_;

#pragma omp parallel num_threads(st_.settings.threads) reduction(|| : rebuild, broken)
    {
    const auto [rowBegin, rowEnd] = rowsOf(gatherSplit_, omp_get_thread_num(), omp_get_num_threads());
    for (std::size_t j = rowBegin; j < rowEnd; ++j) {
        if (frozen && frozen[j] >= skipFrom) {
            // its sum is last pass's, which this one would repeat; held at rest, it does not move
            if (keepPrevious) {
                st_.previousVelocity[j] = st_.velocity[j];
                st_.previousSpin[j] = st_.spin[j];
            }
            continue;
        }
        // the pass and the halo have summed its row, its column and its mirror pairs, where any wrote;
        // the sum of a sphere that nothing touched is zero (clumps and the tools read it)
        Vec3 f = Vec3::Zero(), t = Vec3::Zero();
        if (rowWritten_[j]) {
            f = st_.force[j];
            t = st_.torque[j];
        } else {
            st_.force[j] = f;
            st_.torque[j] = t;
        }
        if (st_.clump[j] >= 0) continue;
        const unsigned dofs = st_.dofs[j];
        const Vec3 total = f + st_.mass[j] * g;
        Vec3 v = st_.velocity[j], w = st_.spin[j];
        Vec3 damping = Vec3::Zero(), dampingTorque = Vec3::Zero();
        if (alpha > 0) {
            for (int k = 0; k < 3; ++k) {
                damping[k] = localDampingForce(total[k], v[k], alpha);
                dampingTorque[k] = localDampingForce(t[k], w[k], alpha);
            }
        }
        Vec3 vNew = v + (dt * st_.inverseMass[j]) * (total + damping);
        Vec3 wNew = w + (dt * st_.inverseInertia[j]) * (t + dampingTorque);
        if (dofs != FreeDofs) {
            double work = 0;
            for (int k = 0; k < 3; ++k)
                if (dofs & (1u << k)) {
                    vNew[k] = v[k];
                    work -= f[k] * v[k]; // the contacts' reaction on the rest of the system
                }
            if (dofs & FixRotation) {
                wNew = w;
                work -= t.dot(w);
            }
            if (energyOn) st_.accBoundary[j] += work * dt;
        }
        if (energyOn && alpha > 0)
            st_.accDamping[j] -= (damping.dot(v + vNew) + dampingTorque.dot(w + wNew)) * (0.5 * dt);
        const Vec3 x = st_.position[j] + dt * vNew;
        if (keepPrevious) {
            st_.previousVelocity[j] = v;
            st_.previousSpin[j] = w;
        }
        st_.velocity[j] = vNew;
        st_.spin[j] = wNew;
        st_.position[j] = x;
        rebuild = rebuild || (x - st_.positionAtBuild[j]).squaredNorm() > halfSkin2;
        // x - x is NaN for NaN or infinite x, so one test covers non-finite states.
        const double probe = (x.x() - x.x()) + (x.y() - x.y()) + (x.z() - x.z()) + (vNew.x() - vNew.x()) +
                             (vNew.y() - vNew.y()) + (vNew.z() - vNew.z()) + (wNew.x() - wNew.x()) +
                             (wNew.y() - wNew.y()) + (wNew.z() - wNew.z());
        broken = broken || probe != 0.0;
        if (bounded)
            broken = broken || x.x() < domainMin.x() || x.y() < domainMin.y() || x.z() < domainMin.z() ||
                     x.x() > domainMax.x() || x.y() > domainMax.y() || x.z() > domainMax.z();
    }
    }
    if (rebuild) st_.rebuildPending = true;
    if (broken) bodiesInvalid_ = true;
}

namespace {
/// One drift of the free-rotor splitting about body axis Axis: the body-frame angular momentum pi turns
/// by -theta about the axis and the orientation q by +theta. The axis is a template argument so that pi
/// stays in registers: with a run-time axis the compiler wrote two components to the stack and read them
/// back as one vector, a stalled store-to-load forward that cost a tenth of a rigid bed's step. One
/// sine and cosine of the half angle serve both turns (the full angle's by the double-angle formulas),
/// and the product with the turn's quaternion, which has one vector component, is written out.
/// halfStepOverInertia is dt / (2 I) per body axis, so that no division waits in the chain of drifts.
template <int Axis>
inline void driftAboutBodyAxis(Vec3& pi, Quat& q, const Vec3& halfStepOverInertia, double fraction) {
    constexpr int a = (Axis + 1) % 3, b = (Axis + 2) % 3;
    const SineCosine half = sineCosine(fraction * halfStepOverInertia[Axis] * pi[Axis]);
    const double c = 1 - 2 * half.sine * half.sine, s = -2 * half.sine * half.cosine; // of -theta
    const double pa = pi[a], pb = pi[b];
    pi[a] = c * pa - s * pb;
    pi[b] = s * pa + c * pb;
    // q (w, v) times (cos h, sin h e): (w cos h - sin h v_e, cos h v + sin h (w e + v x e))
    const Vec3 v = q.vec();
    const double w = q.w();
    Vec3 turned = half.cosine * v;
    turned[Axis] += half.sine * w;
    turned[a] += half.sine * v[b];
    turned[b] -= half.sine * v[a];
    q = Quat(half.cosine * w - half.sine * v[Axis], turned.x(), turned.y(), turned.z());
}
} // namespace

void Simulation::integrateClumps(bool keepPrevious) {
    const std::size_t clumps = st_.clumpMass.size();
    if (clumps == 0) return;
    const double dt = st_.timeStep;
    const double alpha = st_.settings.localDamping;
    const Vec3 g = st_.settings.gravity;
    const double halfSkin2 = 0.25 * st_.skin * st_.skin;
    bool rebuild = false, broken = false;
    const std::vector<std::int32_t>* only = dist_ ? &dist_->clumpsToIntegrate : nullptr;
    const std::size_t bodies = only ? only->size() : clumps;
#pragma omp parallel for schedule(static) num_threads(st_.settings.threads) reduction(|| : rebuild, broken)
    for (std::size_t item = 0; item < bodies; ++item) {
        const std::size_t c = only ? static_cast<std::size_t>((*only)[item]) : item;
        const Vec3 centre = st_.clumpPosition[c];
        Vec3 f = Vec3::Zero(), t = Vec3::Zero();
        for (int s = st_.clumpBegin[c]; s < st_.clumpEnd[c]; ++s) {
            f += st_.force[s];
            t += st_.torque[s] + (st_.position[s] - centre).cross(st_.force[s]);
        }
        st_.clumpForce[c] = f;
        st_.clumpTorque[c] = t;
        const double mass = st_.clumpMass[c];
        f += mass * g + st_.clumpExternalForce[c];
        t += st_.clumpExternalTorque[c];
        const unsigned dofs = st_.clumpDofs[c];
        const Vec3 v = st_.clumpVelocity[c], w = st_.clumpSpin[c];
        Vec3 damping = Vec3::Zero(), dampingTorque = Vec3::Zero();
        if (alpha > 0)
            for (int k = 0; k < 3; ++k) {
                damping[k] = localDampingForce(f[k], v[k], alpha);
                dampingTorque[k] = localDampingForce(t[k], w[k], alpha);
            }
        const double scale = clumpScale(c); // density scaling: inertia only, the weight stays real
        Vec3 vNew = v + (dt / (scale * mass)) * (f + damping);
        double prescribedWork = 0;
        for (int k = 0; k < 3; ++k)
            if (dofs & (1u << k)) {
                vNew[k] = v[k];
                prescribedWork -= st_.clumpForce[c][k] * v[k];
            }
        if (dofs & FixRotation) prescribedWork -= st_.clumpTorque[c].dot(w);
        Quat q = st_.clumpOrientation[c];
        Vec3 wNew = w;
        const unsigned cutPlanes = st_.clumpMirrorCut[c];
        const unsigned cutAxes = (cutPlanes | (cutPlanes >> 3)) & 7u;
        for (int k = 0; k < 3; ++k)
            if (cutAxes & (1u << k)) vNew[k] = 0; // the body is symmetric about the plane: it stays on it
        const unsigned spinAxes = clumpFreeRotationAxes(c);
        if (spinAxes != 7u && !(dofs & FixRotation)) {
            // Held axes, or the symmetry of a cut body, leave one rotation or none; about a fixed axis the
            // rotation is planar: I_aa dw/dt = t_a, exactly integrated in angle.
            wNew.setZero();
            if (std::popcount(spinAxes) == 1) {
                const int axis = std::countr_zero(spinAxes);
                const Mat3 rotation = q.toRotationMatrix();
                const Mat3 inertia = rotation * (clumpScale(c) * st_.clumpInertia[c]).asDiagonal() * rotation.transpose();
                wNew[axis] = w[axis] + dt * (t[axis] + dampingTorque[axis]) / inertia(axis, axis);
                const double angle = wNew[axis] * dt;
                if (angle != 0) q = (Quat(Eigen::AngleAxisd(angle, Vec3::Unit(axis))) * q).normalized();
                st_.clumpAngularMomentum[c] = inertia * wNew;
            } else {
                st_.clumpAngularMomentum[c].setZero();
            }
        } else if (dofs & FixRotation) {
            // Kinematic rotation at the prescribed angular velocity.
            const double angle = w.norm() * dt;
            if (angle > 0) q = (Quat(Eigen::AngleAxisd(angle, w.normalized())) * q).normalized();
        } else {
            // Angular momentum in the space frame takes the torque impulse; the free-rotor drift is the
            // symmetric splitting of Dullweber, Leimkuhler & McLachlan (1997): exact |L|, bounded energy error.
            const Vec3 angMom = st_.clumpAngularMomentum[c] + dt * (t + dampingTorque);
            const Vec3 inertia = scale * st_.clumpInertia[c];
            Mat3 rotation = q.toRotationMatrix();
            Vec3 pi = rotation.transpose() * angMom;
            const Vec3 halfStepOverInertia = (0.5 * dt) * inertia.cwiseInverse();
            driftAboutBodyAxis<0>(pi, q, halfStepOverInertia, 0.5);
            driftAboutBodyAxis<1>(pi, q, halfStepOverInertia, 0.5);
            driftAboutBodyAxis<2>(pi, q, halfStepOverInertia, 1.0);
            driftAboutBodyAxis<1>(pi, q, halfStepOverInertia, 0.5);
            driftAboutBodyAxis<0>(pi, q, halfStepOverInertia, 0.5);
            q.normalize();
            rotation = q.toRotationMatrix();
            st_.clumpAngularMomentum[c] = angMom;
            wNew = rotation * pi.cwiseQuotient(inertia);
        }
        if (st_.settings.trackEnergy) {
            st_.clumpDampingAcc[c] -= (damping.dot(v + vNew) + dampingTorque.dot(w + wNew)) * (0.5 * dt);
            // external loads work on free components only; prescribed ones exchange work with the contacts
            Vec3 loadForce = st_.clumpExternalForce[c], loadTorque = st_.clumpExternalTorque[c];
            for (int k = 0; k < 3; ++k)
                if (dofs & (1u << k)) loadForce[k] = 0;
            if (dofs & FixRotation) loadTorque.setZero();
            st_.clumpWorkAcc[c] += (loadForce.dot(v + vNew) + loadTorque.dot(w + wNew)) * (0.5 * dt) + prescribedWork * dt;
        }
        if (keepPrevious) {
            st_.clumpPreviousPosition[c] = centre;
            st_.clumpPreviousVelocity[c] = v;
            st_.clumpPreviousOrientation[c] = st_.clumpOrientation[c];
        }
        st_.clumpVelocity[c] = vNew;
        st_.clumpSpin[c] = wNew;
        st_.clumpPosition[c] = centre + dt * vNew;
        st_.clumpOrientation[c] = q;
        const Mat3 rotation = q.toRotationMatrix();
        for (int s = st_.clumpBegin[c]; s < st_.clumpEnd[c]; ++s) {
            const Vec3 arm = rotation * st_.memberOffset[s];
            const Vec3 x = st_.clumpPosition[c] + arm;
            st_.position[s] = x;
            st_.velocity[s] = vNew + wNew.cross(arm);
            st_.spin[s] = wNew;
            rebuild = rebuild || (x - st_.positionAtBuild[s]).squaredNorm() > halfSkin2;
        }
        broken = broken || !(st_.clumpPosition[c].allFinite() && vNew.allFinite() && wNew.allFinite());
    }
    if (rebuild) st_.rebuildPending = true;
    if (broken) bodiesInvalid_ = true;
}

void Simulation::updateWalls() {
    if (st_.walls.empty()) return;
    if (dist_ && dist_->wallsMove) shareWallContactForces();
    for (Wall& wall : st_.walls) wall.force.setZero();
    for (std::size_t k = 0; k < st_.wallContactWall.size(); ++k)
        st_.walls[st_.wallContactWall[k]].force += st_.wallContactForce[k];
    const double halfSkin = 0.5 * st_.skin;
    for (Wall& wall : st_.walls) {
        // power the wall puts into the spheres, with the velocity the contacts saw this step
        st_.boundaryWork += wall.force.dot(wall.velocity) * st_.timeStep;
        if (wall.servo) {
            const double measured = wall.force.dot(wall.servoAxis);
            const double speed = std::clamp(wall.servoGain * (wall.servoTargetForce - measured),
                                            -wall.servoMaxSpeed, wall.servoMaxSpeed);
            wall.velocity = speed * wall.servoAxis;
        }
        wall.lastMove.setZero();
        if (wall.velocity.isZero(0.0)) continue;
        const Vec3 move = st_.timeStep * wall.velocity;
        wall.lastMove = move;
        if (wall.kind == WallKind::Plane) {
            wall.point += move;
        } else {
            for (auto& facet : wall.facets)
                for (Vec3& v : facet) v += move;
        }
        wall.displacementSinceBuild += move;
        if (wall.displacementSinceBuild.norm() > halfSkin) st_.rebuildPending = true;
    }
}

void Simulation::step(std::int64_t count) {
    if (!ready_) {
        ensureReady();
        if (st_.timeStep > 0) refreshTimeStep();
    }
    if (!(st_.timeStep > 0))
        throw InputError("engine: the time step is not set; call setTimeStep with a value below the critical one");
    if (lawsDirty_) rebuildLaws();
    if (leadsParallelRun()) leadParallelSteps(count);
    else advance(count);
    addSphereSteps(static_cast<double>(count) * static_cast<double>(st_.radius.size()));
}

void Simulation::advance(std::int64_t count) {
    const bool bonds = !st_.bonds.empty();
    const bool dashpot = anyDashpot_;
    const bool energyOn = st_.settings.trackEnergy;
    using Kernel = void (Simulation::*)();
    // The kernel is chosen once: a scene without bonds, dashpots or energy tracking runs code with none.
    static constexpr Kernel kernels[8] = {
        &Simulation::computePairForces<false, false, false>, &Simulation::computePairForces<false, false, true>,
        &Simulation::computePairForces<false, true, false>,  &Simulation::computePairForces<false, true, true>,
        &Simulation::computePairForces<true, false, false>,  &Simulation::computePairForces<true, false, true>,
        &Simulation::computePairForces<true, true, false>,   &Simulation::computePairForces<true, true, true>};
    const Kernel kernel = kernels[(bonds ? 4 : 0) + (dashpot ? 2 : 0) + (energyOn ? 1 : 0)];
    static constexpr Kernel mirrorKernels[4] = {
        &Simulation::computeMirrorForces<false, false>, &Simulation::computeMirrorForces<false, true>,
        &Simulation::computeMirrorForces<true, false>, &Simulation::computeMirrorForces<true, true>};
    const Kernel mirrorKernel = st_.settings.mirrored() ? mirrorKernels[(dashpot ? 2 : 0) + (energyOn ? 1 : 0)] : nullptr;
    // Each phase's time is booked when timing is on (bdem::setPhaseTiming); otherwise the clock is not read.
    const bool timed = phaseTiming();
    auto lap = timed ? std::chrono::steady_clock::now() : std::chrono::steady_clock::time_point{};
    const auto book = [&](Phase phase) {
        if (!timed) return;
        const auto now = std::chrono::steady_clock::now();
        addPhaseSeconds(phase, std::chrono::duration<double>(now - lap).count());
        lap = now;
    };
    findStillSpheres();
    for (std::int64_t k = 0; k < count; ++k) {
        if (st_.rebuildPending) {
            if (dist_) shareState(false); // every process builds the same tables from the whole state
            buildNeighbours();
            st_.rebuildPending = false;
            refreshTimeStep();
            book(Phase::Rebuild);
        }
        if (!clumpLoads_.empty()) {
            for (const auto& [clump, load] : clumpLoads_)
                load(st_.time, st_.clumpPosition[clump], st_.clumpOrientation[clump], st_.clumpExternalForce[clump],
                     st_.clumpExternalTorque[clump]);
            book(Phase::Loads);
        }
        if (dist_) exchangeGhosts();
        (this->*kernel)();
        book(Phase::PairForces);
        if (dist_) {
            exchangeCrossPairs();
            const auto blocks = static_cast<std::ptrdiff_t>(forceSplit_.size() - 1);
#pragma omp parallel for schedule(static, 1) num_threads(st_.settings.threads)
            for (std::ptrdiff_t block = 0; block < blocks; ++block) addHaloReactions(static_cast<std::size_t>(block));
        }
        if (mirrorKernel) {
            (this->*mirrorKernel)();
            book(Phase::MirrorPairs);
        }
        const bool keepPrevious = energyOn && (k + 1 == count || (st_.steps + 1) % st_.settings.guardInterval == 0);
        gatherAndIntegrate(keepPrevious);
        if (dist_) shareSharedClumps(); // with the loads, before the clumps move
        book(Phase::Integrate);
        if (!st_.clumpMass.empty()) {
            integrateClumps(keepPrevious);
            book(Phase::Clumps);
        }
        if (!st_.walls.empty()) {
            updateWalls();
            book(Phase::Walls);
        }
        st_.time += st_.timeStep;
        ++st_.steps;
        if (keepPrevious) st_.previousKeptAt = st_.steps;
        if (dist_) reduceStepFlags();
        checkGuardsAfterStep();
        if (energyOn && st_.steps % st_.settings.guardInterval == 0) {
            if (dist_) shareState(false);
            checkEnergyGuard();
        }
        book(Phase::Guards);
    }
}

} // namespace bdem::core
