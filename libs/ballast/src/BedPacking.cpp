#include "bdem/ballast/BedPacking.h"

#include "PackingSteps.h"

#include "bdem/base/Error.h"
#include "bdem/base/Log.h"
#include "bdem/base/Progress.h"
#include "bdem/base/Random.h"
#include "bdem/core/Simulation.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <numbers>
#include <unordered_map>

namespace bdem::ballast {

using core::Mat3;
using core::Quat;

namespace {

PhaseControl phaseControl(const PackingSettings& s) { return {s.checkInterval, s.kineticDecay, s.progressInterval}; }


struct Placed {
    std::vector<Vec3> centres;
    double radius;
};

/// Random sequential placement from the floor up: each particle is tried at random positions and
/// orientations in a band above the current level; when a batch of tries fails, the level rises.
std::vector<Placed> placeWithoutOverlaps(const std::vector<ClusterTemplate>& templates, const Vec3& lo, const Vec3& hi,
                                         const PackingSettings& settings, Random& rng) {
    double largest = 0;
    for (const ClusterTemplate& t : templates) largest = std::max(largest, t.radius);
    SphereHash hash(2.0 * largest);
    std::vector<Placed> placed;
    double level = lo.z();
    for (const ClusterTemplate& t : templates) {
        const double reach = t.boundingRadius();
        for (;;) {
            bool accepted = false;
            for (int attempt = 0; attempt < settings.placementTries && !accepted; ++attempt) {
                const Vec3 centre(rng.uniform(lo.x() + reach, hi.x() - reach), rng.uniform(lo.y(), hi.y()),
                                  level + reach * (1.0 + 2.0 * rng.uniform()));
                const Mat3 rotation = randomRotation(rng).toRotationMatrix();
                Placed p{{}, t.radius};
                bool fits = true;
                for (const Vec3& offset : t.centres) {
                    const Vec3 x = centre + rotation * offset;
                    const double r = t.radius;
                    if (x.x() - r < lo.x() || x.x() + r > hi.x() || x.y() - r < lo.y() || x.y() + r > hi.y() ||
                        x.z() - r < lo.z() || hash.overlaps(x, r)) {
                        fits = false;
                        break;
                    }
                    p.centres.push_back(x);
                }
                if (!fits) continue;
                for (const Vec3& x : p.centres) hash.insert(x, t.radius);
                placed.push_back(std::move(p));
                accepted = true;
            }
            if (accepted) break;
            level += settings.placementLevelStep * reach;
        }
    }
    return placed;
}

} // namespace

PackingResult packBed(const std::vector<ClusterTemplate>& templates, const geometry::BedSection& section,
                      const MaterialSet& materials, const PackingSettings& settings, Random& rng) {
    if (templates.empty()) throw InputError("packBed: the gradation stage holds no particles");
    if (!(settings.gravity > 0)) throw std::logic_error("internal: PackingSettings.gravity was not set by the tool");
    PackingResult result;
    Log& log = Log::instance();
    const double halfWidth = section.halfWidthAtFormation();
    const double length = section.size().modelLength;
    // with the centreline a mirror plane, only the half x >= 0 is packed
    const bool mirrored = section.size().mirrorCentreline;
    const Vec3 lo(mirrored ? 0.0 : -halfWidth, 0.0, 0.0), hi(halfWidth, length, INFINITY);
    const bool periodic = section.size().periodicEnds;
    if (periodic) {
        // Two particle sizes: a particle then always has others between it and its own image, and no
        // particle can reach round the period to meet itself.
        double size = 0, extent = 0;
        for (const ClusterTemplate& t : templates) {
            size = std::max(size, t.sieveSize);
            extent = std::max(extent, 2 * t.boundingRadius());
        }
        const double shortest = std::max(2 * size, extent);
        if (!(length > shortest))
            throw InputError("constant/bedSection", "section.modelLength", formatNumber(length),
                             "more than two particle sizes with section.ends = periodic (2 x the largest sieve size, " +
                                 formatNumber(2 * size) + " m, and the longest particle, " + formatNumber(extent) + " m)");
    }

    // ---- placement -------------------------------------------------------------------------------------
    Stopwatch clock;
    const std::vector<Placed> placed = placeWithoutOverlaps(templates, lo, hi, settings, rng);
    double columnTop = 0;
    for (const Placed& p : placed)
        for (const Vec3& x : p.centres) columnTop = std::max(columnTop, x.z() + p.radius);
    result.placed = placed.size();
    log.line("placed " + std::to_string(placed.size()) + " particles without overlaps in a column " +
             formatNumber(columnTop) + " m high, in " + formatDuration(clock.seconds()));
    result.phases.push_back(PhaseReport{"place", 0, 0, clock.seconds(), 0, true});

    // ---- the scene: rigid clumps at scaled density, floor, sides and ends ------------------------------
    core::Simulation sim;
    core::Settings engine;
    engine.gravity = Vec3(0, 0, -settings.gravity);
    engine.localDamping = settings.rainDamping;
    engine.stiffnessConvention = materials.convention;
    engine.trackEnergy = false;
    engine.threads = settings.threads;
    engine.stepLimit = settings.stepLimit;
    engine.domainMin = Vec3(-2 * halfWidth, -length, -1.0);
    engine.domainMax = Vec3(2 * halfWidth, 2 * length, columnTop + 10.0);
    if (periodic) {
        engine.periodicAxis = 1;
        engine.periodicOrigin = 0.0;
        engine.periodicLength = length;
    }
    if (mirrored) {
        engine.mirrorPlanes = 1; // the lower plane on x
        engine.mirrorLower = Vec3::Zero();
    }
    sim.setSettings(engine);
    core::Material scaled = materials.ballast;
    scaled.density *= settings.densityScale;
    const int ballast = sim.addMaterial(scaled);
    const int floorWall = sim.addPlane("floor", Vec3(0, 0, 0), Vec3(0, 0, 1), materials.wall);
    if (!mirrored) sim.addPlane("sideLow", Vec3(-halfWidth, 0, 0), Vec3(1, 0, 0), materials.wall);
    sim.addPlane("sideHigh", Vec3(halfWidth, 0, 0), Vec3(-1, 0, 0), materials.wall);
    const int endLowWall = periodic ? -1 : sim.addPlane("endLow", Vec3(0, 0, 0), Vec3(0, 1, 0), materials.wall);
    const int endHighWall = periodic ? -1 : sim.addPlane("endHigh", Vec3(0, length, 0), Vec3(0, -1, 0), materials.wall);
    std::vector<int> clumpTemplate;
    for (std::size_t p = 0; p < placed.size(); ++p) {
        const core::MassProperties props = clusterMassProperties(placed[p].centres, placed[p].radius, scaled.density);
        sim.addClump(placed[p].centres, std::vector<double>(placed[p].centres.size(), placed[p].radius), ballast, &props,
                     static_cast<int>(p));
        clumpTemplate.push_back(static_cast<int>(p));
    }
    sim.setAutomaticTimeStep(settings.timeStepSafety);
    log.line("rain: " + std::to_string(sim.sphereCount()) + " spheres in " + std::to_string(sim.clumpCount()) +
             " rigid particles, density scaled by " + formatNumber(settings.densityScale) + ", first step " +
             formatNumber(sim.timeStep()) + " s");

    // ---- rain -------------------------------------------------------------------------------------------
    // not before the top of the column could have landed (free fall slowed by the local damping)
    const double fallTime = std::sqrt(2.0 * columnTop / (settings.gravity * (1.0 - settings.rainDamping)));
    const double rainStart = sim.time();
    result.phases.push_back(runPhase(sim, "rain", settings.rainRatio, std::max(settings.rainMaxTime, fallTime), phaseControl(settings),
                                     {}, [&] { return sim.time() - rainStart > fallTime; }));

    // ---- compaction with a temporary plate ------------------------------------------------------------------
    if (settings.compaction != CompactionControl::None) {
        const double top = topOfBed(sim);
        const double plateArea = (mirrored ? 1.0 : 2.0) * section.halfWidthAtSleeperBase() * length;
        const int plate = sim.addPlane("compactionPlate", Vec3(0, 0, top), Vec3(0, 0, -1), materials.wall);
        // The bed weighs densityScale times its real weight here; the plate load follows, so plate load
        // and weight keep the ratio they have at the real density.
        const double force = settings.compactionPressure * plateArea * settings.densityScale;
        std::function<void()> control;
        std::function<bool()> arrived;
        if (settings.compaction == CompactionControl::Force) {
            arrived = [&sim, plate, force] { return -sim.walls()[plate].force.z() > 0.95 * force; };
            // velocity = gain (target - measured), full speed with no contact
            sim.setWallServo(plate, Vec3(0, 0, -1), force, settings.compactionSpeed / force, settings.compactionSpeed);
        } else {
            if (!(settings.compactionLevel < top))
                log.line("compaction: the plate starts at " + formatNumber(top) + " m, below its target level " +
                         formatNumber(settings.compactionLevel) + " m; it stays put");
            sim.setWallVelocity(plate, Vec3(0, 0, settings.compactionLevel < top ? -settings.compactionSpeed : 0.0));
            control = [&sim, plate, &settings] {
                if (sim.walls()[plate].point.z() <= settings.compactionLevel) sim.setWallVelocity(plate, Vec3::Zero());
            };
            arrived = [&sim, plate, &settings] { return sim.walls()[plate].velocity.z() == 0.0; };
        }
        result.phases.push_back(
            runPhase(sim, "compact", settings.compactionRatio, settings.compactionMaxTime, phaseControl(settings), control, arrived));
        log.line("compaction: plate at " + formatNumber(sim.walls()[plate].point.z()) + " m, pressure on the bed " +
                 formatNumber(-sim.walls()[plate].force.z() / settings.densityScale / plateArea) +
                 " Pa at the real density");
    }

    // ---- trim to the section (centroid rule) ------------------------------------------------------------
    core::State state = sim.saveState();
    std::vector<bool> keep(state.radius.size(), true);
    std::vector<int> keptTemplate;
    for (std::size_t c = 0; c < state.clumpMass.size(); ++c) {
        const Vec3& x = state.clumpPosition[c];
        if (section.base().contains(geometry::Vec2(x.x(), x.z()))) keptTemplate.push_back(clumpTemplate[c]);
        else {
            ++result.trimmed;
            for (int k = state.clumpBegin[c]; k < state.clumpEnd[c]; ++k) keep[k] = false;
        }
    }
    state = core::keepSpheres(state, keep);
    // floor and ends stay; the plate and the vertical sides go (the lists are rebuilt on loading)
    state.walls = periodic ? std::vector<core::Wall>{state.walls[floorWall]}
                           : std::vector<core::Wall>{state.walls[floorWall], state.walls[endLowWall], state.walls[endHighWall]};
    state.prepared = false;
    state.energyStarted = false;
    result.clusterTemplate = keptTemplate;
    log.line("trim: removed " + std::to_string(result.trimmed) + " particles whose centroid lies outside the section; " +
             std::to_string(keptTemplate.size()) + " remain");

    // ---- the slopes: walls just outside the trimmed surface, or free ----------------------------------------
    core::Simulation bed;
    bed.loadState(state);
    if (settings.slopeWalls) {
        const double slope = section.size().slope;
        for (int side : {-1, 1}) {
            if (mirrored && side < 0) continue; // the mirror stands for the other slope
            const Vec3 normal = Vec3(-side, 0.0, -slope).normalized();
            Vec3 point(side * halfWidth, 0.0, 0.0);
            double clearance = 0;
            for (std::size_t k = 0; k < state.radius.size(); ++k)
                clearance = std::min(clearance, normal.dot(state.position[k] - point) - state.radius[k]);
            point += clearance * normal; // moved out until no sphere touches it
            bed.addPlane(side < 0 ? "slopeLow" : "slopeHigh", point, normal, materials.wall);
        }
    }

    // ---- settle the trimmed bed as rigid particles, mass still scaled ----------------------------------------
    core::Settings settleSettings = bed.settings();
    settleSettings.localDamping = settings.relaxDamping;
    bed.setSettings(settleSettings);
    bed.setAutomaticTimeStep(settings.timeStepSafety);
    result.phases.push_back(runPhase(bed, "settle", settings.relaxRatio, settings.relaxMaxTime, phaseControl(settings)));

    // ---- unload: weight back to the real one -------------------------------------------------------------------
    // Gravity / densityScale on densityScale times the mass gives the real weight, so the contacts unload
    // elastically to the forces of the real bed while the clumps' long step still holds.
    core::Settings unload = bed.settings();
    unload.gravity = Vec3(0, 0, -settings.gravity / settings.densityScale);
    bed.setSettings(unload);
    result.phases.push_back(runPhase(bed, "unload", settings.relaxRatio, settings.relaxMaxTime, phaseControl(settings)));

    // ---- bonded clusters at the real density and gravity: the same forces, so a short check ----------------
    state = clumpsToClusters(bed.saveState(), templates, keptTemplate, materials.ballast.density, materials.bond);
    state.settings.gravity = Vec3(0, 0, -settings.gravity);
    state.settings.trackEnergy = true; // the energy guard watches the bonded bed from here on
    core::Simulation clusters;
    clusters.loadState(state);
    clusters.setAutomaticTimeStep(settings.timeStepSafety);
    const std::size_t brokenBefore = clusters.bondBreaks().size();
    // the clusters start from the clumps' equilibrium, so only the ratio is waited for
    PhaseReport relax = runPhase(clusters, "relax", settings.relaxRatio, settings.relaxMaxTime, phaseControl(settings), {}, {}, false);
    result.phases.push_back(relax);
    result.bondsBrokenWhileRelaxing = clusters.bondBreaks().size() - brokenBefore;
    if (!relax.converged)
        throw NumericalError("relax: the unbalanced-force ratio is " + formatNumber(relax.finalRatio) + " after " +
                             formatNumber(relax.simulatedTime) + " s, above the target " +
                             formatNumber(settings.relaxRatio) +
                             "; raise relax.maxTime or relax.ratio in system/packBedDict");
    result.state = clusters.saveState();
    return result;
}

} // namespace bdem::ballast
