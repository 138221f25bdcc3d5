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

PhaseControl phaseControl(const PackingSettings& s) {
    PhaseControl control;
    control.checkInterval = s.checkInterval;
    control.kineticDecay = s.kineticDecay;
    control.progressInterval = s.progressInterval;
    control.checkpointEvery = s.checkpointEvery;
    return control;
}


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

/// The compacted bed cut to the section by the centroid rule: the clumps whose centroid lies outside go.
/// The floor and ends stay; the plate and the vertical sides go (the neighbour lists are rebuilt on
/// loading). What stays is put in space order again, since the rain mixed it; a particle's group is the
/// index of its template, so `keptTemplate` gets the template of each clump that stays.
core::State trimToSection(const core::State& compacted, const geometry::BedSection& section, bool periodic,
                          std::vector<double>& keptTemplate) {
    std::vector<bool> keep(compacted.radius.size(), true);
    for (std::size_t c = 0; c < compacted.clumpMass.size(); ++c) {
        const Vec3& x = compacted.clumpPosition[c];
        if (!section.base().contains(geometry::Vec2(x.x(), x.z())))
            for (int k = compacted.clumpBegin[c]; k < compacted.clumpEnd[c]; ++k) keep[k] = false;
    }
    core::State state = core::keepSpheres(compacted, keep);
    state.prepared = false;
    core::spatialOrder(state);
    keptTemplate.clear();
    for (const std::int32_t first : state.clumpBegin) keptTemplate.push_back(static_cast<double>(state.group[first]));
    std::vector<core::Wall> walls;
    for (const core::Wall& w : state.walls)
        if (w.name == "floor" || (!periodic && (w.name == "endLow" || w.name == "endHigh"))) walls.push_back(w);
    state.walls = walls;
    state.energyStarted = false;
    return state;
}

/// Walls on the trimmed slopes, moved out until no sphere of `state` touches them.
void addSlopeWalls(core::Simulation& bed, const core::State& state, const geometry::BedSection& section, bool mirrored,
                   const core::WallMaterial& material) {
    const double slope = section.size().slope;
    const double halfWidth = section.halfWidthAtFormation();
    for (int side : {-1, 1}) {
        if (mirrored && side < 0) continue; // the mirror stands for the other slope
        const Vec3 normal = Vec3(-side, 0.0, -slope).normalized();
        Vec3 point(side * halfWidth, 0.0, 0.0);
        double clearance = 0;
        for (std::size_t k = 0; k < state.radius.size(); ++k)
            clearance = std::min(clearance, normal.dot(state.position[k] - point) - state.radius[k]);
        point += clearance * normal;
        bed.addPlane(side < 0 ? "slopeLow" : "slopeHigh", point, normal, material);
    }
}

// The generator's words as numbers a checkpoint record holds exactly: each 64-bit word as two 32-bit halves.
std::vector<double> rngAsNumbers(const Random& rng) {
    std::vector<double> numbers;
    for (std::uint64_t word : rng.state()) numbers.insert(numbers.end(), {static_cast<double>(word >> 32), static_cast<double>(word & 0xffffffffu)});
    return numbers;
}

bool restoreRng(Random& rng, const std::vector<double>& numbers) {
    if (numbers.empty() || numbers.size() % 2 != 0) return false;
    std::vector<std::uint64_t> words;
    for (std::size_t k = 0; k < numbers.size(); k += 2)
        words.push_back((static_cast<std::uint64_t>(numbers[k]) << 32) | static_cast<std::uint64_t>(numbers[k + 1]));
    return rng.restore(words);
}

} // namespace

PackingResult packBed(const std::vector<ClusterTemplate>& templates, const geometry::BedSection& section,
                      const MaterialSet& materials, const PackingSettings& settings, Random& rng,
                      const StageCheckpoints& checkpoints) {
    if (templates.empty()) throw InputError("packBed: the gradation stage holds no particles");
    if (!(settings.gravity > 0)) throw std::logic_error("internal: PackingSettings.gravity was not set by the tool");
    PackingResult result;
    Log& log = Log::instance();
    const double halfWidth = section.halfWidthAtFormation();
    const double length = section.size().modelLength;
    // with the centreline a mirror plane, only the half x >= 0 is packed; with mirror ends, only the half
    // bay between the sleeper's mid-plane and mid-crib
    const bool mirrored = section.size().mirrorCentreline;
    using Ends = geometry::BedSectionSize::Ends;
    const Ends ends = section.size().ends;
    const Vec3 lo(mirrored ? 0.0 : -halfWidth, section.modelStart(), 0.0), hi(halfWidth, section.modelEnd(), INFINITY);
    const bool periodic = ends == Ends::Periodic;
    if (ends != Ends::Walls) {
        // Two particle sizes in the bay: a particle then always has others between it and its own image
        // (round the period, or through the far mirror plane), and none meets itself across the bay.
        double size = 0, extent = 0;
        for (const ClusterTemplate& t : templates) {
            size = std::max(size, t.sieveSize);
            extent = std::max(extent, 2 * t.boundingRadius());
        }
        const double shortest = std::max(2 * size, extent);
        if (!(length > shortest))
            throw InputError("constant/bedSection", "section.modelLength", formatNumber(length),
                             "more than two particle sizes with section.ends = " +
                                 std::string(periodic ? "periodic" : "mirror") + " (2 x the largest sieve size, " +
                                 formatNumber(2 * size) + " m, and the longest particle, " + formatNumber(extent) + " m)");
    }

    PhaseChain chain(checkpoints, phaseControl(settings));
    auto& values = chain.values();
    core::State state;
    if (chain.resuming()) {
        state = chain.state();
        log.line("packBed: resuming with " + std::to_string(chain.reports().size()) + " of its phases done");
    }

    // ---- placement, and the scene: rigid clumps at scaled density, floor, sides and ends ----------------
    core::Material scaled = materials.ballast;
    scaled.density *= settings.densityScale;
    if (chain.begin("place") != PhaseChain::Start::Done) {
        Stopwatch clock;
        const std::vector<Placed> placed = placeWithoutOverlaps(templates, lo, hi, settings, rng);
        double columnTop = 0;
        for (const Placed& p : placed)
            for (const Vec3& x : p.centres) columnTop = std::max(columnTop, x.z() + p.radius);
        log.line("placed " + std::to_string(placed.size()) + " particles without overlaps in a column " +
                 formatNumber(columnTop) + " m high, in " + formatDuration(clock.seconds()));
        chain.record(PhaseReport{"place", 0, 0, clock.seconds(), 0, true});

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
        if (mirrored) engine.mirrorPlanes |= 1; // the lower plane on x, at 0
        if (ends == Ends::Mirror) {
            engine.mirrorPlanes |= 2 | 16; // the lower and the upper plane on y
            engine.mirrorLower.y() = section.modelStart();
            engine.mirrorUpper.y() = section.modelEnd();
        }
        sim.setSettings(engine);
        const int ballast = sim.addMaterial(scaled);
        sim.addPlane("floor", Vec3(0, 0, 0), Vec3(0, 0, 1), materials.wall);
        if (!mirrored) sim.addPlane("sideLow", Vec3(-halfWidth, 0, 0), Vec3(1, 0, 0), materials.wall);
        sim.addPlane("sideHigh", Vec3(halfWidth, 0, 0), Vec3(-1, 0, 0), materials.wall);
        if (ends == Ends::Walls) {
            sim.addPlane("endLow", Vec3(0, 0, 0), Vec3(0, 1, 0), materials.wall);
            sim.addPlane("endHigh", Vec3(0, length, 0), Vec3(0, -1, 0), materials.wall);
        }
        // a particle's group is the index of its template: the clumps are renumbered below
        for (std::size_t p = 0; p < placed.size(); ++p) {
            const core::MassProperties props = clusterMassProperties(placed[p].centres, placed[p].radius, scaled.density);
            sim.addClump(placed[p].centres, std::vector<double>(placed[p].centres.size(), placed[p].radius), ballast, &props,
                         static_cast<int>(p));
        }
        sim.setAutomaticTimeStep(settings.timeStepSafety);
        log.line("rain: " + std::to_string(sim.sphereCount()) + " spheres in " + std::to_string(sim.clumpCount()) +
                 " rigid particles, density scaled by " + formatNumber(settings.densityScale) + ", first step " +
                 formatNumber(sim.timeStep()) + " s");
        values["placed"] = {static_cast<double>(placed.size())};
        values["columnTop"] = {columnTop};
        values["rng"] = rngAsNumbers(rng);
        // placed band by band, at random across each band, which is the worst order for the caches
        // (doc/engine.md, "Spheres in space order")
        state = sim.saveState();
        state.prepared = false; // nothing touches yet: the neighbour tables hold no history to lose
        core::spatialOrder(state);
        chain.end(state);
    } else if (!restoreRng(rng, values["rng"])) {
        throw InputError(checkpoints.resumeSource + ": the checkpoint holds no valid random-number state; start again with -overwrite");
    }
    result.placed = static_cast<std::size_t>(valueOf(values, "placed", checkpoints.resumeSource));
    const double columnTop = valueOf(values, "columnTop", checkpoints.resumeSource);

    // ---- rain -------------------------------------------------------------------------------------------
    if (const auto start = chain.begin("rain", "rain.maxTime"); start != PhaseChain::Start::Done) {
        core::Simulation sim;
        sim.loadState(state);
        // not before the top of the column could have landed (free fall slowed by the local damping)
        const double fallTime = std::sqrt(2.0 * columnTop / (settings.gravity * (1.0 - settings.rainDamping)));
        chain.run(sim, settings.rainRatio, std::max(settings.rainMaxTime, fallTime), {},
                  [&] { return sim.time() - chain.phaseStart() > fallTime; });
        state = sim.saveState();
        chain.end(state);
    }

    // ---- compaction with a temporary plate ------------------------------------------------------------------
    if (settings.compaction != CompactionControl::None) {
        if (const auto start = chain.begin("compact", "compaction.maxTime"); start != PhaseChain::Start::Done) {
            core::Simulation sim;
            sim.loadState(state);
            const double plateArea =
                section.widthShare() * 2.0 * section.halfWidthAtSleeperBase() * (section.modelEnd() - section.modelStart());
            // The bed weighs densityScale times its real weight here; the plate load follows, so plate load
            // and weight keep the ratio they have at the real density.
            const double force = settings.compactionPressure * plateArea * settings.densityScale;
            if (start == PhaseChain::Start::Fresh) {
                const double top = topOfBed(sim);
                values["plate"] = {static_cast<double>(sim.addPlane("compactionPlate", Vec3(0, 0, top), Vec3(0, 0, -1), materials.wall))};
                if (settings.compaction == CompactionControl::Force) {
                    // velocity = gain (target - measured), full speed with no contact
                    sim.setWallServo(static_cast<int>(values["plate"][0]), Vec3(0, 0, -1), force,
                                     settings.compactionSpeed / force, settings.compactionSpeed);
                } else {
                    if (!(settings.compactionLevel < top))
                        log.line("compaction: the plate starts at " + formatNumber(top) + " m, below its target level " +
                                 formatNumber(settings.compactionLevel) + " m; it stays put");
                    sim.setWallVelocity(static_cast<int>(values["plate"][0]),
                                        Vec3(0, 0, settings.compactionLevel < top ? -settings.compactionSpeed : 0.0));
                }
            }
            const int plate = static_cast<int>(valueOf(values, "plate", checkpoints.resumeSource));
            std::function<void()> control;
            std::function<bool()> arrived;
            if (settings.compaction == CompactionControl::Force) {
                arrived = [&sim, plate, force] { return -sim.walls()[plate].force.z() > 0.95 * force; };
            } else {
                control = [&sim, plate, &settings] {
                    if (sim.walls()[plate].point.z() <= settings.compactionLevel) sim.setWallVelocity(plate, Vec3::Zero());
                };
                arrived = [&sim, plate] { return sim.walls()[plate].velocity.z() == 0.0; };
            }
            chain.run(sim, settings.compactionRatio, settings.compactionMaxTime, control, arrived);
            log.line("compaction: plate at " + formatNumber(sim.walls()[plate].point.z()) + " m, pressure on the bed " +
                     formatNumber(-sim.walls()[plate].force.z() / settings.densityScale / plateArea) +
                     " Pa at the real density");
            state = sim.saveState();
            chain.end(state);
        }
    }

    // ---- trim to the section (centroid rule), the slopes, and settling as rigid particles ----------------
    // From here on the bed may also be at rest by creep: a bed whose slopes creep slowly never reaches the
    // ratio (doc/engine.md, "Why the small beds reach the ratio")
    chain.setCreepCriterion(settings.relaxCreepSpeed, settings.relaxCreepWindow, settings.relaxCreepRatio);
    if (const auto start = chain.begin("settle", "relax.maxTime"); start != PhaseChain::Start::Done) {
        core::Simulation bed;
        if (start == PhaseChain::Start::Fresh) {
            std::vector<double>& kept = values["keptTemplate"];
            state = trimToSection(state, section, periodic, kept);
            values["trimmed"] = {static_cast<double>(result.placed - kept.size())};
            log.line("trim: removed " + std::to_string(result.placed - kept.size()) +
                     " particles whose centroid lies outside the section; " + std::to_string(kept.size()) + " remain");
            bed.loadState(state);
            if (settings.slopeWalls) addSlopeWalls(bed, state, section, mirrored, materials.wall);
            core::Settings settleSettings = bed.settings();
            settleSettings.localDamping = settings.relaxDamping;
            bed.setSettings(settleSettings);
            bed.setAutomaticTimeStep(settings.timeStepSafety);
        } else {
            bed.loadState(state);
        }
        chain.run(bed, settings.relaxRatio, settings.relaxMaxTime);
        state = bed.saveState();
        chain.end(state);
    }
    result.trimmed = static_cast<std::size_t>(valueOf(values, "trimmed", checkpoints.resumeSource));
    std::vector<int> keptTemplate;
    for (double t : values["keptTemplate"]) keptTemplate.push_back(static_cast<int>(t));

    // ---- unload: weight back to the real one -------------------------------------------------------------------
    // Gravity / densityScale on densityScale times the mass gives the real weight, so the contacts unload
    // elastically to the forces of the real bed while the clumps' long step still holds.
    if (const auto start = chain.begin("unload", "relax.maxTime"); start != PhaseChain::Start::Done) {
        if (start == PhaseChain::Start::Fresh) state.settings.gravity = Vec3(0, 0, -settings.gravity / settings.densityScale);
        core::Simulation bed;
        bed.loadState(state);
        // Scaled masses under the real weight: the real bed's motion, sqrt(densityScale) times slower, so its
        // creep and its time limit are taken at the real bed's pace (in the settle phase the weight is scaled
        // too: not so). Coming to rest here, as rigid particles at their long step, is several times cheaper
        // than in the bonded relaxation (doc/case.md, packBed).
        const double timeScale = std::sqrt(settings.densityScale);
        chain.setCreepTimeScale(timeScale);
        chain.run(bed, settings.relaxRatio, settings.relaxMaxTime * timeScale);
        chain.setCreepTimeScale(1.0);
        state = bed.saveState();
        chain.end(state);
    }

    // ---- bonded clusters at the real density and gravity: the same forces, so a short check ----------------
    if (const auto start = chain.begin("relax", "relax.maxTime"); start != PhaseChain::Start::Done) {
        if (start == PhaseChain::Start::Fresh) {
            state = clumpsToClusters(state, templates, keptTemplate, materials.ballast.density, materials.bond);
            state.settings.gravity = Vec3(0, 0, -settings.gravity);
            state.settings.trackEnergy = true; // the energy guard watches the bonded bed from here on
        }
        core::Simulation clusters;
        clusters.loadState(state);
        if (start == PhaseChain::Start::Fresh) {
            clusters.setAutomaticTimeStep(settings.timeStepSafety);
            values["breaksBeforeRelax"] = {static_cast<double>(clusters.bondBreaks().size())};
        }
        // the clusters start from the clumps' equilibrium, so only the ratio is waited for
        // not at rest in its time limit: the stage fails below, and the phase is not recorded as done, so
        // that a resume with a raised limit goes on within it from its last checkpoint
        const bool atRest = chain.run(clusters, settings.relaxRatio, settings.relaxMaxTime, {}, {}, false).converged;
        state = clusters.saveState();
        if (atRest) chain.end(state);
    }
    result.phases = chain.reports();
    const PhaseReport& relax = result.phases.back();
    result.bondsBrokenWhileRelaxing =
        state.breaks.size() - static_cast<std::size_t>(valueOf(values, "breaksBeforeRelax", checkpoints.resumeSource));
    if (!relax.converged) {
        const std::string creep = settings.relaxCreepSpeed > 0
                                      ? ", and its mass centre sank " + formatNumber(relax.creepSpeed) +
                                            " m/s over the last window, not below relax.creepSpeed = " +
                                            formatNumber(settings.relaxCreepSpeed) + " m/s"
                                      : "";
        throw NumericalError("relax: the unbalanced-force ratio is " + formatNumber(relax.finalRatio) + " after " +
                             formatNumber(relax.simulatedTime) + " s, above the target " +
                             formatNumber(settings.relaxRatio) + creep +
                             "; raise relax.maxTime (-resume then goes on from the last checkpoint), relax.ratio or relax.creepSpeed in system/packBedDict");
    }
    result.clusterTemplate = keptTemplate;
    result.state = state;
    return result;
}

} // namespace bdem::ballast
