#include "bdem/ballast/SleeperPlacement.h"

#include "PackingSteps.h"

#include "bdem/base/Error.h"
#include "bdem/base/Log.h"
#include "bdem/base/Random.h"
#include "bdem/core/State.h"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <map>
#include <set>

namespace bdem::ballast {

void requireSet(double value, const char* what) {
    if (std::isnan(value)) throw std::logic_error(std::string("internal: ") + what + " was not set by the tool");
}


using core::Mat3;

namespace {

/// The highest solid point in each column of a grid in x-y: where a particle dropped there lands first.
class HeightMap {
public:
    HeightMap(double x0, double x1, double y0, double y1, double cell, double floor)
        : x0_(x0), y0_(y0), cell_(cell), nx_(std::max(1, static_cast<int>(std::ceil((x1 - x0) / cell)))),
          ny_(std::max(1, static_cast<int>(std::ceil((y1 - y0) / cell)))), h_(static_cast<std::size_t>(nx_) * ny_, floor) {}
    void raise(const Vec3& c, double r) {
        forCells(c.x(), c.y(), r, [&](double& h) { h = std::max(h, c.z() + r); });
    }
    double highestUnder(double x, double y, double reach) {
        double top = -INFINITY;
        forCells(x, y, reach, [&](double& h) { top = std::max(top, h); });
        return top;
    }

private:
    template <class F>
    void forCells(double x, double y, double r, F&& f) {
        const int i0 = std::clamp(static_cast<int>(std::floor((x - r - x0_) / cell_)), 0, nx_ - 1);
        const int i1 = std::clamp(static_cast<int>(std::floor((x + r - x0_) / cell_)), 0, nx_ - 1);
        const int j0 = std::clamp(static_cast<int>(std::floor((y - r - y0_) / cell_)), 0, ny_ - 1);
        const int j1 = std::clamp(static_cast<int>(std::floor((y + r - y0_) / cell_)), 0, ny_ - 1);
        for (int j = j0; j <= j1; ++j)
            for (int i = i0; i <= i1; ++i) f(h_[static_cast<std::size_t>(j) * nx_ + i]);
    }
    double x0_, y0_, cell_;
    int nx_, ny_;
    std::vector<double> h_;
};

PhaseControl phaseControl(const RelaxSettings& r) {
    PhaseControl control;
    control.checkInterval = r.checkInterval;
    control.kineticDecay = r.kineticDecay;
    control.progressInterval = r.progressInterval;
    return control;
}

void requireRelaxSettings(const RelaxSettings& r) {
    requireSet(r.stepFactor, "RelaxSettings.stepFactor");
    requireSet(r.timeStepSafety, "RelaxSettings.timeStepSafety");
    requireSet(r.damping, "RelaxSettings.damping");
    requireSet(r.ratio, "RelaxSettings.ratio");
    requireSet(r.maxTime, "RelaxSettings.maxTime");
}


[[noreturn]] void failToRelax(const RelaxOutcome& outcome, const RelaxSettings& r, const std::string& dictionary) {
    const std::string creep = r.creepSpeed > 0 ? ", and the bed did not come to rest by creep either (relax.creepSpeed = " +
                                                     formatNumber(r.creepSpeed) + " m/s)"
                                               : "";
    // below the ratio but not calm: the motion had not died down from its peak (run.kineticDecay)
    if (outcome.finalRatio < r.ratio)
        throw NumericalError("relax: the unbalanced-force ratio is " + formatNumber(outcome.finalRatio) + " after " +
                             formatNumber(outcome.simulatedTime) + " s, below the target " + formatNumber(r.ratio) +
                             ", but the kinetic energy had not fallen to run.kineticDecay = " + formatNumber(r.kineticDecay) +
                             " of its peak" + creep + "; raise relax.maxTime (-resume then goes on from the last checkpoint), run.kineticDecay or relax.creepSpeed in " +
                             dictionary);
    throw NumericalError("relax: the unbalanced-force ratio is " + formatNumber(outcome.finalRatio) + " after " +
                         formatNumber(outcome.simulatedTime) + " s, above the target " + formatNumber(r.ratio) + creep +
                         "; raise relax.maxTime (-resume then goes on from the last checkpoint), relax.ratio or relax.creepSpeed in " + dictionary);
}

/// Groups (particles) of the free spheres for which `hit` holds for any member.
std::set<int> groupsWhere(const core::State& s, const std::function<bool(std::size_t)>& hit) {
    std::set<int> groups;
    for (std::size_t k = 0; k < s.radius.size(); ++k)
        if (s.clump[k] < 0 && hit(k)) groups.insert(s.group[k]);
    return groups;
}

/// Mass centroid of each group of free spheres.
std::map<int, Vec3> groupCentroids(const core::State& s) {
    std::map<int, std::pair<Vec3, double>> sums;
    for (std::size_t k = 0; k < s.radius.size(); ++k) {
        if (s.clump[k] >= 0) continue;
        // explicit zero: a default-constructed Eigen vector holds whatever the memory held
        auto& [moment, mass] = sums.try_emplace(s.group[k], Vec3::Zero(), 0.0).first->second;
        moment += s.mass[k] * s.position[k];
        mass += s.mass[k];
    }
    std::map<int, Vec3> out;
    // a particle that crossed a periodic end is judged where it is in the model, not where it wandered
    for (const auto& [g, sum] : sums) out[g] = s.settings.wrapped(sum.first / sum.second);
    return out;
}

} // namespace

bool sphereTouchesSolid(const geometry::Solid& solid, const Vec3& x, double r, double tolerance) {
    const Vec3 lo = solid.lower(), hi = solid.upper();
    for (int a = 0; a < 3; ++a)
        if (x[a] + r < lo[a] || x[a] - r > hi[a]) return false;
    if (solid.contains(x)) return true;
    return solid.distanceToSurface(x) < r * (1.0 - tolerance);
}

namespace {

// the shift that puts the sleeper's own frame at its design place: base at the section's thickness,
// centred on the bay
Vec3 designOffsetOf(const geometry::Solid& solidInOwnFrame, const geometry::BedSection& section) {
    return Vec3(0.0, 0.5 * section.size().modelLength, section.size().thickness - solidInOwnFrame.lower().z());
}

} // namespace

void requireSleeperFits(const geometry::Solid& solidInOwnFrame, const geometry::BedSection& section) {
    const double length = section.size().modelLength;
    const geometry::Solid atDesign = solidInOwnFrame.transformed(Mat3::Identity(), designOffsetOf(solidInOwnFrame, section));
    if (atDesign.lower().y() < 0 || atDesign.upper().y() > length)
        throw InputError("constant/sleeper: the sleeper is " + formatNumber(atDesign.upper().y() - atDesign.lower().y()) +
                         " m wide, more than the model length " + formatNumber(length) +
                         " m (section.modelLength in constant/bedSection: the bay along the track must hold its sleeper)");
    if (atDesign.upper().x() > section.halfWidthAtSleeperBase() || atDesign.lower().x() < -section.halfWidthAtSleeperBase())
        throw InputError("constant/sleeper: the sleeper (half length " + formatNumber(atDesign.upper().x()) +
                         " m) reaches beyond the bed top (half width " + formatNumber(section.halfWidthAtSleeperBase()) +
                         " m at the sleeper base; section.topWidth in constant/bedSection)");
}

SleeperPlacementResult placeSleeper(const core::State& bed, const std::vector<ClusterTemplate>& templates,
                                    const geometry::BedSection& section, const MaterialSet& materials,
                                    const geometry::Solid& solidInOwnFrame, const std::vector<Vec3>& fasteners,
                                    const SleeperPlacementSettings& settings, Random& rng,
                                    const StageCheckpoints& checkpoints) {
    Log& log = Log::instance();
    SleeperPlacementResult result;
    // Everything before the fill's first step (removal, the sleeper, the dropped particles) is made again
    // on resume: it takes no step and draws the same numbers, so it comes out the same.
    PhaseControl control = phaseControl(settings.relax);
    control.checkpointEvery = settings.checkpointEvery;
    PhaseChain chain(checkpoints, control);
    auto& values = chain.values();
    const std::string& source = checkpoints.resumeSource;
    if (templates.empty()) throw InputError("placeSleeper: the gradation stage holds no particles to fill the cribs with");
    if (!bed.clumpMass.empty())
        throw InputError("placeSleeper: the input stage already holds a rigid body (a sleeper?); give -from packBed");
    requireSleeperFits(solidInOwnFrame, section);
    const double length = section.size().modelLength;
    const double design = section.size().thickness;
    const Vec3 designOffset = designOffsetOf(solidInOwnFrame, section);
    const geometry::Solid atDesign = solidInOwnFrame.transformed(Mat3::Identity(), designOffset);
    if (std::abs(atDesign.upper().x() - section.size().shoulderStart) > 1e-3)
        log.line("note: the shoulder heap begins at |x| = " + formatNumber(section.size().shoulderStart) +
                 " m (section.shoulderStart) but the sleeper ends at " + formatNumber(atDesign.upper().x()) + " m");

    // ---- ballast in the sleeper's place goes, whole particles ----------------------------------------------
    std::set<int> hit;
    if (settings.removal == RemovalRule::AnySphere) {
        hit = groupsWhere(bed, [&](std::size_t k) {
            return sphereTouchesSolid(atDesign, bed.settings.wrapped(bed.position[k]), bed.radius[k], settings.removalTolerance);
        });
    } else {
        for (const auto& [group, centroid] : groupCentroids(bed))
            if (atDesign.contains(centroid)) hit.insert(group);
    }
    std::vector<bool> keep(bed.radius.size(), true);
    int maxGroup = -1;
    double lift = 0; // what still reaches into the solid at the design level holds the sleeper up
    for (std::size_t k = 0; k < bed.radius.size(); ++k) {
        maxGroup = std::max(maxGroup, bed.group[k]);
        if (hit.count(bed.group[k])) {
            keep[k] = false;
            result.massRemoved += bed.mass[k];
        } else if (sphereTouchesSolid(atDesign, bed.settings.wrapped(bed.position[k]), bed.radius[k], settings.removalTolerance)) {
            lift = std::max(lift, bed.position[k].z() + bed.radius[k] - design);
        }
    }
    result.clustersRemoved = hit.size();
    core::State state = core::keepSpheres(bed, keep);
    log.line("removed " + std::to_string(hit.size()) + " particles (" + formatNumber(result.massRemoved) + " kg) " +
             (settings.removal == RemovalRule::AnySphere ? "that reach into the sleeper solid"
                                                         : "whose centroid lies in the sleeper solid"));
    const Vec3 offset = designOffset + Vec3(0, 0, lift);
    const geometry::Solid solid = solidInOwnFrame.transformed(Mat3::Identity(), offset);
    const Vec3 lo = solid.lower(), hi = solid.upper();
    if (lift > 0)
        log.line("the sleeper starts " + formatNumber(lift) + " m above its design level, on the ballast that stays; "
                 "it seats itself in the final relaxation");

    // ---- the sleeper clump, held at the design level -------------------------------------------------------
    core::Simulation sim;
    sim.loadState(state);
    core::Settings engine = sim.settings();
    engine.trackEnergy = false;
    engine.localDamping = settings.fillDamping;
    engine.threads = settings.relax.threads;
    sim.setSettings(engine);
    int ballastMaterial = -1;
    std::string known;
    for (std::size_t m = 0; m < sim.materials().size(); ++m) {
        if (sim.materials()[m].name == materials.ballast.name) ballastMaterial = static_cast<int>(m);
        known += (known.empty() ? "'" : ", '") + sim.materials()[m].name + "'";
    }
    if (ballastMaterial < 0)
        throw InputError("placeSleeper: the bed has no material named '" + materials.ballast.name +
                         "' (it has " + (known.empty() ? std::string("none") : known) +
                         "); was it packed with another constant/materials?");
    const int sleeperMaterial = sim.addMaterial(materials.sleeper);
    // A bed mirrored at the centreline gets the half sleeper x > 0, one with mirror ends the half beyond
    // the sleeper's mid-plane (the lower plane on y): a part of the whole body, which the planes cut, with
    // its share of the mass and inertia about the whole sleeper's centroid.
    const unsigned cut = static_cast<unsigned>(bed.settings.mirrorPlanes) & (1u | 2u);
    const bool mirrorX = cut & 1u, mirrorY = cut & 2u;
    const double midPlane = 0.5 * (lo.y() + hi.y());
    if (mirrorY && std::abs(bed.settings.mirrorLower.y() - midPlane) > 1e-9 * std::max(1.0, length))
        throw InputError("placeSleeper: the bed's mirror plane at y = " + formatNumber(bed.settings.mirrorLower.y()) +
                         " m is not the sleeper's mid-plane y = " + formatNumber(midPlane) +
                         " m; was the bed packed with another section.modelLength in constant/bedSection?");
    std::vector<Vec3> centres = sleeperSphereCentres(solid, settings.sphereRadius, settings.sphereSpacing, mirrorX, mirrorY);
    if (mirrorX) std::erase_if(centres, [](const Vec3& c) { return !(c.x() > 0); });
    if (mirrorY) std::erase_if(centres, [midPlane](const Vec3& c) { return !(c.y() > midPlane); });
    if (centres.empty())
        throw InputError("system/placeSleeperDict: sleeper.sphereRadius " + formatNumber(settings.sphereRadius) +
                         " m is too large for the sleeper solid; no sphere fits inside it");
    core::MassProperties props;
    props.volume = solid.moments().volume;
    props.mass = materials.sleeper.density * props.volume;
    props.centroid = solid.moments().centroid;
    props.inertia = materials.sleeper.density * solid.moments().inertia;
    const double share = (mirrorX ? 0.5 : 1.0) * (mirrorY ? 0.5 : 1.0);
    props.mass *= share;
    props.volume *= share;
    props.inertia *= share;
    const int sleeperClump =
        sim.addClump(centres, std::vector<double>(centres.size(), settings.sphereRadius), sleeperMaterial, &props, -1);
    if (cut) sim.setClumpMirrorCut(sleeperClump, cut);
    sim.setClumpDofs(sleeperClump, core::FixAll);
    const std::size_t bedSpheres = state.radius.size();
    // held means prescribed velocity: zero it, or the old bed would drift at its last speed
    for (std::size_t k = 0; k < bedSpheres; ++k) {
        sim.setSphereVelocity(static_cast<int>(k), Vec3::Zero(), Vec3::Zero());
        sim.setSphereDofs(static_cast<int>(k), core::FixAll);
    }
    result.sleeperSpheres = centres.size();
    result.sleeperMass = props.mass;
    result.sleeperVolume = props.volume;
    {
        const core::State now = sim.saveState();
        result.sleeper.clump = sleeperClump;
        result.sleeper.sphereRadius = settings.sphereRadius;
        result.sleeper.vertices = solid.vertices();
        result.sleeper.triangles = solid.triangles();
        for (const Vec3& f : fasteners)
            if (!mirrorX || f.x() > 0) result.sleeper.fasteners.push_back(f + offset); // the model's rail seat
        result.sleeper.centroidAtCreation = now.clumpPosition[sleeperClump];
        result.sleeper.orientationAtCreation = now.clumpOrientation[sleeperClump];
        result.sleeper.designLevel = design;
        result.startLevel = design + lift;
    }
    log.line("sleeper: " + std::to_string(centres.size()) + " spheres of radius " + formatNumber(settings.sphereRadius) +
             " m, mass " + formatNumber(props.mass) + " kg, volume " + formatNumber(props.volume) + " m^3, base at " +
             formatNumber(design + lift) + " m");

    // ---- fill cribs and shoulders: drop rigid particles onto a height map -----------------------------------
    const geometry::Polygon& full = section.full();
    const geometry::Polygon& base = section.base();
    const double halfWidth = section.halfWidthAtSleeperBase();
    double bedSolid = 0;
    for (double r : bed.radius) bedSolid += 4.0 / 3.0 * std::numbers::pi * r * r * r;
    // the share of the section and of the bay that the model holds, as the bed was packed (its planes)
    const int bedPlanes = bed.settings.mirrorPlanes;
    const double widthShare = (bedPlanes & 1) ? 0.5 : 1.0;
    const double modelStart = (bedPlanes & 2) ? bed.settings.mirrorLower.y() : 0.0;
    const double modelEnd = (bedPlanes & 16) ? bed.settings.mirrorUpper.y() : length;
    const double modelledLength = modelEnd - modelStart;
    const double solidFraction = std::clamp(bedSolid / (widthShare * base.area() * modelledLength), 0.2, 0.8);
    // depth of the region to fill at x: from the base section's top to the full section's surface
    auto fillDepth = [&](double x) {
        const auto [fullFloor, fullTop] = full.verticalExtent(x);
        const auto [baseFloor, baseTop] = base.verticalExtent(x);
        (void)fullFloor;
        (void)baseFloor;
        if (std::isnan(fullTop)) return 0.0;
        return std::max(0.0, fullTop - (std::isnan(baseTop) ? 0.0 : baseTop));
    };
    const double fillVolume = widthShare * (full.area() - base.area()) * modelledLength - props.volume;
    const double targetMass = settings.overfill * solidFraction * materials.ballast.density * std::max(0.0, fillVolume);
    double maxDepth = 0, largest = 0;
    for (int k = 0; k <= 200; ++k) maxDepth = std::max(maxDepth, fillDepth(-halfWidth + 2 * halfWidth * k / 200.0));
    for (const ClusterTemplate& t : templates) largest = std::max(largest, t.boundingRadius());
    HeightMap heights(-halfWidth, halfWidth, modelStart, modelEnd, 0.5 * largest, design);
    SphereHash hash(2.0 * largest);
    {
        const core::State now = sim.saveState();
        const double period = now.settings.periodic() ? length : 0.0;
        for (std::size_t k = 0; k < now.radius.size(); ++k) {
            const Vec3 at = now.settings.wrapped(now.position[k]);
            heights.raise(at, now.radius[k]);
            hash.insert(at, now.radius[k]);
            // with periodic ends a sphere near one end also stands in the way of a particle at the other
            if (period > 0) {
                if (at.y() < 2.0 * largest) hash.insert(at + Vec3(0, period, 0), now.radius[k]);
                if (at.y() > period - 2.0 * largest) hash.insert(at - Vec3(0, period, 0), now.radius[k]);
            }
        }
    }
    core::Material scaled = materials.ballast;
    scaled.name = materials.ballast.name + "Filling";
    scaled.density *= settings.densityScale;
    const int fillMaterial = sim.addMaterial(scaled);
    std::vector<int> clumpTemplate(sim.clumpCount(), -1);
    double dropped = 0, highest = design;
    int group = maxGroup + 1;
    const double sleeperHalfWidth = 0.5 * (hi.y() - lo.y()), yc = 0.5 * length;
    // a particle must start clear of the plane walls (the slopes lean in above the bed) and not far above
    // the section's surface, or a column could grow into a tower that topples
    auto clearOfWalls = [&](const Vec3& p, double r) {
        for (const core::Wall& w : sim.walls())
            if (w.kind == core::WallKind::Plane && w.normal.dot(p - w.point) < r) return false;
        return true;
    };
    int missesInARow = 0;
    while (dropped < targetMass && maxDepth > 0 && missesInARow < 2000) {
        const int pick = static_cast<int>(rng.uniform() * static_cast<double>(templates.size())) %
                         static_cast<int>(templates.size());
        const ClusterTemplate& t = templates[pick];
        const double reach = t.boundingRadius();
        if (2 * reach >= modelledLength || 2 * reach >= 2 * halfWidth) {
            ++missesInARow;
            continue;
        }
        // a column in proportion to the depth to fill there, not over the sleeper
        double x = 0, y = 0;
        for (int tries = 0;; ++tries) {
            if (tries > 100000) throw NumericalError("placeSleeper: found no column to drop a particle in");
            x = rng.uniform(mirrorX ? reach : -halfWidth + reach, halfWidth - reach);
            y = rng.uniform(modelStart + reach, modelEnd - reach);
            if (std::abs(x) <= hi.x() && std::abs(y - yc) <= sleeperHalfWidth) continue;
            if (rng.uniform() * maxDepth <= fillDepth(x)) break;
        }
        const Mat3 rotation = randomRotation(rng).toRotationMatrix();
        double z = heights.highestUnder(x, y, reach) + reach * 1.001;
        const double ceiling = full.verticalExtent(x).second + 2.0 * reach;
        std::vector<Vec3> members;
        bool fits = false;
        while (z <= ceiling) {
            members.clear();
            bool free = true, clear = true;
            for (const Vec3& o : t.centres) {
                const Vec3 p = Vec3(x, y, z) + rotation * o;
                if (hash.overlaps(p, t.radius)) free = false;
                if (!clearOfWalls(p, t.radius)) clear = false;
                members.push_back(p);
            }
            if (!clear) break; // lifting it only takes it further behind a slope
            if (free) {
                fits = true;
                break;
            }
            z += 0.25 * reach;
        }
        if (!fits) {
            ++missesInARow;
            continue;
        }
        missesInARow = 0;
        for (const Vec3& p : members) {
            hash.insert(p, t.radius);
            heights.raise(p, t.radius);
            highest = std::max(highest, p.z() + t.radius);
        }
        const core::MassProperties mp = clusterMassProperties(members, t.radius, scaled.density);
        sim.addClump(members, std::vector<double>(members.size(), t.radius), fillMaterial, &mp, group++);
        clumpTemplate.push_back(pick);
        dropped += mp.mass / settings.densityScale;
        ++result.clustersDropped;
    }
    log.line("fill: dropped " + std::to_string(result.clustersDropped) + " particles (" + formatNumber(dropped) +
             " kg) into cribs and shoulders, " + formatNumber(settings.overfill) + " times what the region holds at the bed's solid fraction " +
             formatNumber(solidFraction));

    sim.setAutomaticTimeStep(settings.relax.timeStepSafety);
    const double fallTime = std::sqrt(2.0 * (highest - design) / (engine.gravity.norm() * (1.0 - settings.fillDamping)));
    // the fill need not reach its ratio: it only has to be down and calm before it is trimmed
    core::State filled;
    const PhaseChain::Start fillStart = chain.begin("fill", "fill.maxTime");
    if (fillStart != PhaseChain::Start::Done) {
        if (fillStart == PhaseChain::Start::Continue) sim.loadState(chain.state());
        chain.run(sim, settings.fillRatio, settings.fillMaxTime + fallTime, {},
                  [&] { return sim.time() - chain.phaseStart() > fallTime; });
        filled = sim.saveState();
        chain.end(filled);
    }

    // ---- trim the fill to the section (centroid inside, not on the sleeper), then bonded clusters ----------
    auto trimmedAndBonded = [&] {
        core::State bonded = fillStart == PhaseChain::Start::Done ? chain.state() : filled;
        std::vector<bool> keepFill(bonded.radius.size(), true);
        std::vector<int> keptTemplate;
        std::size_t added = 0;
        double massAdded = 0;
        for (std::size_t c = 0; c < bonded.clumpMass.size(); ++c) {
            if (clumpTemplate[c] < 0) {
                keptTemplate.push_back(-1);
                continue;
            }
            const Vec3 p = bonded.settings.wrapped(bonded.clumpPosition[c]);
            const bool onSleeper = std::abs(p.x()) <= hi.x() && std::abs(p.y() - yc) <= sleeperHalfWidth;
            if (full.contains(geometry::Vec2(p.x(), p.z())) && !onSleeper) {
                keptTemplate.push_back(clumpTemplate[c]);
                ++added;
                massAdded += bonded.clumpMass[c] / settings.densityScale;
            } else {
                for (int k = bonded.clumpBegin[c]; k < bonded.clumpEnd[c]; ++k) keepFill[k] = false;
            }
        }
        values["fill.kept"] = {static_cast<double>(added)};
        values["fill.keptMass"] = {massAdded};
        bonded = core::keepSpheres(bonded, keepFill);
        bonded.prepared = false;
        log.line("fill: kept " + std::to_string(added) + " particles (" + formatNumber(massAdded) +
                 " kg) whose centroid lies in the section and not on the sleeper");

        // No unloading first: the weight-induced overlaps at the scaled density are of the order of
        // densityScale * m g / kn (about 1e-6 m for a 30 g particle at 100 times), so their spring-back at
        // the real weight is negligible.
        bonded = clumpsToClusters(bonded, templates, keptTemplate, materials.ballast.density, materials.bond);
        for (std::size_t k = 0; k < bonded.radius.size(); ++k) {
            if (bonded.material[k] == fillMaterial) bonded.material[k] = ballastMaterial;
            if (bonded.clump[k] < 0) bonded.dofs[k] = core::FreeDofs;
        }
        // the scaled copy of the ballast material, added last for the fill, is used by no sphere now
        if (fillMaterial != static_cast<int>(bonded.materials.size()) - 1)
            throw std::logic_error("placeSleeper: the fill's material is not the last one; it cannot be dropped");
        bonded.materials.erase(bonded.materials.begin() + fillMaterial);
        bonded.clumpDofs[sleeperClump] = settings.sleeperFree ? core::FreeDofs : core::FixAll;
        bonded.settings.gravity = engine.gravity;
        bonded.settings.localDamping = settings.relax.damping;
        bonded.settings.trackEnergy = true;
        return bonded;
    };
    requireRelaxSettings(settings.relax);
    const RelaxSettings& r = settings.relax;
    chain.setCreepCriterion(r.creepSpeed, r.creepWindow, r.creepRatio);
    // The bed's criteria weigh every particle alike, so one light sleeper can still rock when they hold
    // (the quick sleeper came out at 2.6 cm/s and 1.07 rad/s on two of its ten base bins). voidSleeper
    // holds it still, so without this the normal case alone started its load from a moving sleeper.
    const SleeperRecord& sleeper = result.sleeper;
    const int clump = sleeper.clump;
    BodyAtRest sleeperAtRest;
    if (settings.sleeperFree && settings.sleeperSpeed > 0)
        sleeperAtRest = {"sleeper",
                         [&](const core::Simulation& relaxing) {
                             return sleeper.fastestPointSpeed(relaxing.clumpPosition(clump), relaxing.clumpOrientation(clump),
                                                              relaxing.clumpVelocity(clump), relaxing.clumpAngularVelocity(clump));
                         },
                         settings.sleeperSpeed, clump};
    const RelaxOutcome relaxed =
        relaxBed(trimmedAndBonded, r.rigid, r.timeStepSafety, r.ratio, r.maxTime, r.stepFactor, true, chain, sleeperAtRest);
    result.clustersAdded = static_cast<std::size_t>(valueOf(values, "fill.kept", source));
    result.massAdded = valueOf(values, "fill.keptMass", source);
    result.phases = chain.reports();
    result.bondsBrokenWhileRelaxing = relaxed.bondsBroken;
    result.sleeperSpeed = sleeper.fastestPointSpeed(relaxed.state.clumpPosition[clump], relaxed.state.clumpOrientation[clump],
                                                    relaxed.state.clumpVelocity[clump], relaxed.state.clumpSpin[clump]);
    if (!relaxed.converged) {
        if (sleeperAtRest && !(result.sleeperSpeed < settings.sleeperSpeed)) {
            const std::string bedState = relaxed.finalRatio < r.ratio ? "the bed met its ratio"
                                                                 : "the bed's unbalanced-force ratio is " + formatNumber(relaxed.finalRatio) +
                                                                       ", above its target " + formatNumber(r.ratio) + " too";
            throw NumericalError("relax: the sleeper still moves at " + formatNumber(result.sleeperSpeed) + " m/s (its fastest point) after " +
                                 formatNumber(relaxed.simulatedTime) + " s, not below relax.sleeperSpeed = " +
                                 formatNumber(settings.sleeperSpeed) + " m/s (" + bedState + "); raise relax.maxTime (-resume then goes on from the last checkpoint) or relax.sleeperSpeed in "
                                 "system/placeSleeperDict");
        }
        failToRelax(relaxed, settings.relax, "system/placeSleeperDict");
    }
    result.state = relaxed.state;
    result.seatingLevel = result.sleeper.baseLevel(result.state);
    log.line("relax: the sleeper's fastest point moves at " + formatNumber(result.sleeperSpeed) + " m/s" +
             (sleeperAtRest ? " (at rest below relax.sleeperSpeed = " + formatNumber(settings.sleeperSpeed) + " m/s)" : std::string()));
    return result;
}

const std::vector<std::string>& supportCaseNames() {
    static const std::vector<std::string> names = {"normal", "endsHanging", "middleHanging", "endsAndMiddleHanging"};
    return names;
}

std::vector<VoidRegion> namedVoids(const std::string& caseName, double unsupported, double depth, double width,
                                   const SleeperRecord& sleeper, const core::State& state) {
    const geometry::Solid solid = sleeper.solid(state);
    const Vec3 lo = solid.lower(), hi = solid.upper();
    const double base = lo.z();
    const double w = width > 0 ? width : hi.y() - lo.y();
    const double yc = 0.5 * (lo.y() + hi.y());
    std::vector<std::pair<double, double>> spans; // along x
    const double xc = 0.5 * (lo.x() + hi.x()); // the sleeper's centre as it lies now, not the slice's
    if (caseName == "normal") {
    } else if (caseName == "endsHanging") {
        spans = {{lo.x(), lo.x() + 0.5 * unsupported}, {hi.x() - 0.5 * unsupported, hi.x()}};
    } else if (caseName == "middleHanging") {
        spans = {{xc - 0.5 * unsupported, xc + 0.5 * unsupported}};
    } else if (caseName == "endsAndMiddleHanging") {
        spans = {{lo.x(), lo.x() + 0.25 * unsupported},
                 {xc - 0.25 * unsupported, xc + 0.25 * unsupported},
                 {hi.x() - 0.25 * unsupported, hi.x()}};
    } else {
        std::string list;
        for (const std::string& n : supportCaseNames()) list += (list.empty() ? "" : ", ") + n;
        throw InputError("system/voidSleeperDict: void.case '" + caseName + "' is not a support case; allowed: " + list +
                         ", custom");
    }
    std::vector<VoidRegion> regions;
    for (std::size_t k = 0; k < spans.size(); ++k) {
        const Vec3 a(spans[k].first, yc - 0.5 * w, base - depth), b(spans[k].second, yc + 0.5 * w, base + sleeper.sphereRadius);
        const std::string name = caseName + std::to_string(k + 1);
        regions.push_back({name, geometry::boxSolid(a, b, name)});
    }
    return regions;
}

void checkVoid(const VoidRegion& region, const SleeperRecord& sleeper, const core::State& state,
               const geometry::BedSection& section) {
    const geometry::Solid solid = sleeper.solid(state);
    const Vec3 lo = region.solid.lower(), hi = region.solid.upper();
    const Vec3 slo = solid.lower(), shi = solid.upper();
    const double tol = 1e-6;
    auto fail = [&](const std::string& why) {
        throw InputError("void region '" + region.name + "' (x " + formatNumber(lo.x()) + " to " + formatNumber(hi.x()) +
                         ", y " + formatNumber(lo.y()) + " to " + formatNumber(hi.y()) + ", z " + formatNumber(lo.z()) +
                         " to " + formatNumber(hi.z()) + " m): " + why);
    };
    if (lo.x() < slo.x() - tol || hi.x() > shi.x() + tol)
        fail("it does not lie under the sleeper: it reaches beyond the sleeper's ends at x = " + formatNumber(slo.x()) +
             " and " + formatNumber(shi.x()) + " m");
    if (hi.y() < slo.y() || lo.y() > shi.y())
        fail("it does not lie under the sleeper: the sleeper spans y " + formatNumber(slo.y()) + " to " +
             formatNumber(shi.y()) + " m");
    if (!(lo.z() < slo.z()))
        fail("it does not lie under the sleeper: its bottom is not below the sleeper base at z = " + formatNumber(slo.z()) + " m");
    if (lo.z() < 0) fail("it reaches below the formation (z = 0)");
    if (lo.y() < -tol || hi.y() > section.size().modelLength + tol)
        fail("it reaches outside the model length (y 0 to " + formatNumber(section.size().modelLength) + " m)");
    for (double x : {lo.x(), hi.x()})
        if (!section.full().contains(geometry::Vec2(x, lo.z())))
            fail("it reaches outside the bed section at x = " + formatNumber(x) + " m");
}

namespace {
/// Remove what the rule takes from each region; adds to the per-region counts. Returns how many
/// particles went.
std::size_t clearVoids(core::State& state, const std::vector<VoidRegion>& regions, RemovalRule rule, VoidResult& result) {
    std::vector<bool> keep(state.radius.size(), true);
    std::set<int> gone;
    for (std::size_t r = 0; r < regions.size(); ++r) {
        std::set<int> hit;
        if (rule == RemovalRule::AnySphere) {
            hit = groupsWhere(state, [&](std::size_t k) {
                return sphereTouchesSolid(regions[r].solid, state.settings.wrapped(state.position[k]), state.radius[k]);
            });
        } else {
            for (const auto& [g, c] : groupCentroids(state))
                if (regions[r].solid.contains(c)) hit.insert(g);
        }
        for (std::size_t k = 0; k < state.radius.size(); ++k)
            if (state.clump[k] < 0 && hit.count(state.group[k]) && !gone.count(state.group[k])) {
                keep[k] = false;
                result.massRemoved[r] += state.mass[k];
                ++result.spheresRemoved;
            }
        for (int g : hit)
            if (gone.insert(g).second) ++result.clustersRemoved[r];
    }
    if (!gone.empty()) {
        state = core::keepSpheres(state, keep);
        state.prepared = false;
    }
    return gone.size();
}
} // namespace

namespace {
// What the passes have counted so far, in a chain's values, so that a resumed run goes on counting.
void storeCounts(const VoidResult& r, std::map<std::string, std::vector<double>>& values) {
    values["void.clustersRemoved"].assign(r.clustersRemoved.begin(), r.clustersRemoved.end());
    values["void.massRemoved"] = r.massRemoved;
    values["void.spheresRemoved"] = {static_cast<double>(r.spheresRemoved)};
    values["void.passes"] = {static_cast<double>(r.passes)};
    values["void.bondsBroken"] = {static_cast<double>(r.bondsBrokenWhileRelaxing)};
}

void loadCounts(VoidResult& r, std::map<std::string, std::vector<double>>& values, const std::string& source) {
    const std::vector<double>& clusters = values["void.clustersRemoved"];
    const std::vector<double>& mass = values["void.massRemoved"];
    if (clusters.size() != r.clustersRemoved.size() || mass.size() != r.massRemoved.size())
        throw InputError(source + ": the checkpoint counts removals for " + std::to_string(clusters.size()) +
                         " voids, this run has " + std::to_string(r.clustersRemoved.size()) + "; start again with -overwrite");
    for (std::size_t k = 0; k < clusters.size(); ++k) r.clustersRemoved[k] = static_cast<std::size_t>(clusters[k]);
    r.massRemoved = mass;
    r.spheresRemoved = static_cast<std::size_t>(valueOf(values, "void.spheresRemoved", source));
    r.passes = static_cast<int>(valueOf(values, "void.passes", source));
    r.bondsBrokenWhileRelaxing = static_cast<std::size_t>(valueOf(values, "void.bondsBroken", source));
}
} // namespace

VoidResult voidSleeper(const core::State& placed, const SleeperRecord& sleeper, const std::vector<VoidRegion>& regions,
                       const VoidSettings& settings, const StageCheckpoints& checkpoints) {
    VoidResult result;
    result.clustersRemoved.assign(regions.size(), 0);
    result.massRemoved.assign(regions.size(), 0.0);
    if (regions.empty()) {
        result.state = placed;
        return result;
    }
    requireRelaxSettings(settings.relax);
    PhaseControl control = phaseControl(settings.relax);
    control.checkpointEvery = settings.checkpointEvery;
    PhaseChain chain(checkpoints, control);
    auto& values = chain.values();
    const std::string& source = checkpoints.resumeSource;
    core::State state;
    std::size_t removed = 0;
    if (chain.resuming()) {
        // the passes that had ended (their voids cleared again after them) are skipped whole
        loadCounts(result, values, source);
        removed = static_cast<std::size_t>(valueOf(values, "void.pending", source));
        for (int pass = 1; pass <= result.passes; ++pass)
            for (const char* phase : {"relax", "bonds"})
                if (chain.begin(phase, "relax.maxTime") != PhaseChain::Start::Done)
                    throw InputError(source + ": the checkpoint's record says " + std::to_string(result.passes) +
                                     " passes ended but not their phases; start again with -overwrite");
        state = chain.state();
    } else {
        state = placed;
        state.clumpDofs[sleeper.clump] = settings.sleeperHeld ? core::FixAll : core::FreeDofs;
        if (settings.sleeperHeld) { // held at rest, not at its last speed
            state.clumpVelocity[sleeper.clump].setZero();
            state.clumpSpin[sleeper.clump].setZero();
            state.clumpAngularMomentum[sleeper.clump].setZero();
        }
        state.settings.localDamping = settings.relax.damping;
        state.settings.threads = settings.relax.threads;
        // Particles next to a void can roll into it while the bed relaxes (at an end, the shoulder's toe):
        // they are taken out too, and the bed relaxes again, until the voids stay clear.
        removed = clearVoids(state, regions, settings.rule, result);
    }
    const RelaxSettings& r = settings.relax;
    chain.setCreepCriterion(r.creepSpeed, r.creepWindow, r.creepRatio);
    for (int pass = result.passes + 1; removed > 0; ++pass) {
        if (pass > settings.maxPasses)
            throw NumericalError("voidSleeper: after " + std::to_string(settings.maxPasses) + " relaxations " +
                                 std::to_string(removed) +
                                 " particles still roll into the voids; raise void.passes in system/voidSleeperDict "
                                 "or make the voids shallower (void.depth)");
        storeCounts(result, values);
        values["void.pending"] = {static_cast<double>(removed)};
        Log::instance().line("pass " + std::to_string(pass) + ": removed " + std::to_string(removed) +
                             " particles from the voids; relaxing");
        // after the first pass only a few particles went: the ratio decides, and the next check of the
        // voids catches any that were still rolling
        const RelaxOutcome relaxed =
            relaxBed([&state] { return state; }, r.rigid, r.timeStepSafety, r.ratio, r.maxTime, r.stepFactor, pass == 1, chain);
        result.bondsBrokenWhileRelaxing += relaxed.bondsBroken;
        if (!relaxed.converged) failToRelax(relaxed, settings.relax, "system/voidSleeperDict");
        state = relaxed.state;
        removed = clearVoids(state, regions, settings.rule, result);
        ++result.passes;
    }
    result.phases = chain.reports();
    result.state = state;
    // the sleeper is held during the cyclic test only if the test says so: hand it on free
    result.state.clumpDofs[sleeper.clump] = core::FreeDofs;
    return result;
}

} // namespace bdem::ballast
