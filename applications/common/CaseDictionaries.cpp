#include "CaseDictionaries.h"

#include "bdem/ballast/Sleeper.h"
#include "bdem/base/Error.h"

#include <sstream>

namespace bdem::apps {

using namespace config;

const Schema& materialsSchema() {
    static const Schema schema = [] {
        const ballast::MaterialSet defaults{}; // Table 1, as the library declares it
        Schema s("constant/materials", "contact and bond properties (defaults: Table 1 of the reference study)");
        s.choice("contact.stiffnessConvention", "perBallSeries", {"perBallSeries", "perContact"},
                 "perBallSeries: each body carries kn, ks and a contact takes them in series (PFC 4, the study's "
                 "reading); perContact: the values are the contact's")
            .real("ballast.normalStiffness", defaults.ballast.normalStiffness, positive(), "ballast sphere normal stiffness kn [N/m]")
            .real("ballast.shearStiffness", defaults.ballast.shearStiffness, positive(), "ballast sphere shear stiffness ks [N/m]")
            .real("ballast.friction", defaults.ballast.friction, nonNegative(), "ballast friction coefficient [-]")
            .real("ballast.density", defaults.ballast.density, positive(), "ballast density [kg/m^3]")
            .real("ballast.bondNormalStrength", defaults.bond.normal, positive(), "contact bond tensile strength [N]")
            .real("ballast.bondShearStrength", defaults.bond.shear, positive(), "contact bond shear strength [N]")
            .real("sleeper.normalStiffness", defaults.sleeper.normalStiffness, positive(), "sleeper sphere normal stiffness kn [N/m]")
            .real("sleeper.shearStiffness", defaults.sleeper.shearStiffness, positive(), "sleeper sphere shear stiffness ks [N/m]")
            .real("sleeper.friction", defaults.sleeper.friction, nonNegative(), "sleeper friction coefficient [-]")
            .real("sleeper.density", defaults.sleeper.density, positive(), "sleeper density [kg/m^3]")
            .real("wall.normalStiffness", defaults.wall.normalStiffness, positive(), "wall normal stiffness kn [N/m]")
            .real("wall.shearStiffness", defaults.wall.shearStiffness, positive(), "wall shear stiffness ks [N/m]")
            .real("wall.friction", defaults.wall.friction, nonNegative(), "wall friction coefficient [-]");
        return s;
    }();
    return schema;
}

const Schema& bedSectionSchema() {
    static const Schema schema = [] {
        // The upper bounds are far beyond any track (100 m wide, 10 m deep) and keep the packing's cell
        // arithmetic finite: a width of 1e308 would overflow the integer cell indices before any check.
        const geometry::BedSectionSize defaults{}; // the code cross-section, as the library declares it
        Schema s("constant/bedSection", "ballast bed cross-section (x along the sleeper, z up, formation at z = 0)");
        s.real("section.topWidth", defaults.topWidth, openRange(0, 100), "bed top width, measured at the crib level [m]")
            .real("section.thickness", defaults.thickness, openRange(0, 10), "ballast thickness under the sleeper base [m]")
            .real("section.slope", defaults.slope, closed(0, 100), "side slope, horizontal run per unit rise (1:1.75) [-]")
            .real("section.shoulderHeap", defaults.shoulderHeap, closed(0, 10), "shoulder heaped above the crib level [m]")
            .real("section.cribHeight", defaults.cribHeight, closed(0, 10),
                  "crib surface above the sleeper base: the sleeper's height at its centre [m]")
            .real("section.shoulderStart", defaults.shoulderStart, openRange(0, 50), "|x| where the shoulder heap begins: the sleeper end [m]")
            .real("section.modelLength", defaults.modelLength, openRange(0, 100), "model length along the track: one sleeper spacing [m]")
            .choice("section.ends", "walls", {"walls", "periodic", "mirror"},
                    "the model's ends along the track: walls, a bay boxed in by two end walls; periodic, the bay "
                    "repeats every section.modelLength (a track with a sleeper every modelLength); mirror, the same "
                    "track at half the cost: only the half bay y from modelLength/2 to modelLength, between mirror "
                    "planes at the sleeper's mid-plane and at mid-crib; pushLateral, which keeps that symmetry, "
                    "still runs on the whole scene rebuilt from the model. packBed applies it, the later tools run "
                    "with the bed's")
            .choice("section.symmetry", "none", {"none", "centreline"},
                    "none: the whole cross-section; centreline: only the half x >= 0, with a mirror plane at the "
                    "track centreline x = 0 that stands for the other half (the support cases and the cyclic load "
                    "are symmetric about it); pushLateral, which is not, runs on the whole scene rebuilt from the "
                    "half. Forces, masses and counts the tools report are the model's (a half; a quarter with "
                    "section.ends = mirror)");
        return s;
    }();
    return schema;
}

ballast::MaterialSet readMaterials(const Dictionary& d) {
    ballast::MaterialSet m;
    m.convention = d.choice<core::StiffnessConvention>("contact.stiffnessConvention",
                                                       {{"perContact", core::StiffnessConvention::PerContact},
                                                        {"perBallSeries", core::StiffnessConvention::PerBallSeries}});
    m.ballast.normalStiffness = d.real("ballast.normalStiffness");
    m.ballast.shearStiffness = d.real("ballast.shearStiffness");
    m.ballast.friction = d.real("ballast.friction");
    m.ballast.density = d.real("ballast.density");
    m.bond.normal = d.real("ballast.bondNormalStrength");
    m.bond.shear = d.real("ballast.bondShearStrength");
    m.sleeper.normalStiffness = d.real("sleeper.normalStiffness");
    m.sleeper.shearStiffness = d.real("sleeper.shearStiffness");
    m.sleeper.friction = d.real("sleeper.friction");
    m.sleeper.density = d.real("sleeper.density");
    m.wall.normalStiffness = d.real("wall.normalStiffness");
    m.wall.shearStiffness = d.real("wall.shearStiffness");
    m.wall.friction = d.real("wall.friction");
    return m;
}

geometry::BedSectionSize readBedSection(const Dictionary& d) {
    geometry::BedSectionSize s;
    s.topWidth = d.real("section.topWidth");
    s.thickness = d.real("section.thickness");
    s.slope = d.real("section.slope");
    s.shoulderHeap = d.real("section.shoulderHeap");
    s.cribHeight = d.real("section.cribHeight");
    s.shoulderStart = d.real("section.shoulderStart");
    s.modelLength = d.real("section.modelLength");
    using Ends = geometry::BedSectionSize::Ends;
    s.ends = d.choice<Ends>("section.ends", {{"walls", Ends::Walls}, {"periodic", Ends::Periodic}, {"mirror", Ends::Mirror}});
    s.mirrorCentreline = d.choice<bool>("section.symmetry", {{"none", false}, {"centreline", true}});
    return s;
}

void addRelaxationKeys(Schema& s) {
    const ballast::RelaxSettings defaults{}; // the library's own defaults, where it has them
    s.real("run.timeStepSafety", 0.5, openRange(0, 1), "time step as a fraction of the critical one [-]")
        .integer("run.checkInterval", defaults.checkInterval, closed(1, 1e7), "steps between convergence checks [-]")
        .real("run.kineticDecay", defaults.kineticDecay, openRange(0, 1),
              "a phase ends only when its kinetic energy has fallen below this fraction of its peak [-]")
        .choice("relax.particles", "rigid", {"rigid", "bonded"},
                "rigid: the ballast relaxes as rigid particles (a step several times longer), then its bonds "
                "settle; bonded: as bonded clusters throughout")
        .real("relax.densityScaling", 1.0, closed(1, 100),
              "quasi-static density scaling: the lightest bodies get heavier (gravity still on their real mass, "
              "so the equilibrium is the real one) until the step can be this many times longer; 1: off [-]")
        .real("relax.damping", 0.7, halfOpen(0, 1), "local damping while relaxing [-]")
        .real("relax.ratio", 0.01, positive(), "equilibrium: mean unbalanced force / mean contact force below this [-]")
        .real("relax.maxTime", 2.0, positive(),
              "longest simulated relaxation; ending it neither at the ratio nor at rest by creep is an error [s]");
    addCreepKeys(s, {defaults.creepSpeed, defaults.creepWindow, defaults.creepRatio});
    s.real("report.supportBin", 0.1, positive(), "bin width along the sleeper for the base support [m]");
}

void addCreepKeys(Schema& s, const CreepKeys& defaults) {
    s.real("relax.creepSpeed", defaults.speed, nonNegative(),
           "at rest also when the mass centre of the moving bodies (placeSleeper leaves a free sleeper out: relax.sleeperSpeed "
           "judges it) sinks slower than this over each of two consecutive windows of relax.creepWindow with the "
           "ratio below relax.creepRatio (a bed whose slopes creep never reaches the ratio; doc/case.md, packBed); "
           "0: the ratio only [m/s]")
        .real("relax.creepWindow", defaults.window, positive(), "the window over which the creep is measured [s]")
        .real("relax.creepRatio", defaults.ratio, positive(),
              "at rest by creep only below this unbalanced-force ratio: a bed out of balance hardly sinks while "
              "its contacts rebalance elastically [-]");
}

CreepKeys readCreep(const Dictionary& d) {
    return {d.real("relax.creepSpeed"), d.real("relax.creepWindow"), d.real("relax.creepRatio")};
}

ballast::RelaxSettings readRelaxation(const Dictionary& d, int threads, double progressInterval) {
    ballast::RelaxSettings r;
    r.rigid = d.choice<bool>("relax.particles", {{"rigid", true}, {"bonded", false}});
    r.timeStepSafety = d.real("run.timeStepSafety");
    r.checkInterval = static_cast<int>(d.integer("run.checkInterval"));
    r.kineticDecay = d.real("run.kineticDecay");
    r.stepFactor = d.real("relax.densityScaling");
    r.damping = d.real("relax.damping");
    r.ratio = d.real("relax.ratio");
    r.maxTime = d.real("relax.maxTime");
    const CreepKeys creep = readCreep(d);
    r.creepSpeed = creep.speed;
    r.creepWindow = creep.window;
    r.creepRatio = creep.ratio;
    r.threads = threads;
    r.progressInterval = progressInterval;
    return r;
}

const config::Schema& sleeperSchema() {
    static const config::Schema schema = [] {
        const ballast::SleeperProfile defaults{}; // type III, as the library declares it
        Schema s("constant/sleeper", "the sleeper: type III profile (defaults) or a closed mesh; density in constant/materials");
        s.choice("sleeper.shape", "profile", {"profile", "mesh"},
                 "profile: the keys below; mesh: the closed triangle mesh in sleeper.mesh")
            .text("sleeper.mesh", "", "OFF or STL file relative to the case, base at its lowest z, centred on x = y = 0 [-]")
            .text("sleeper.fasteners", "",
                  "mesh only: fastener points 'x y z; x y z; ...' in the mesh frame; empty: those of the profile keys [m]")
            .real("profile.length", defaults.length, positive(), "sleeper length [m]")
            .real("profile.railSeatHeight", defaults.railSeatHeight, positive(), "height at the rail seats [m]")
            .real("profile.centreHeight", defaults.centreHeight, positive(), "height at the centre [m]")
            .real("profile.baseWidth", defaults.baseWidth, positive(), "width at the base [m]")
            .real("profile.topWidth", defaults.topWidth, positive(), "width at the top [m]")
            .real("profile.railSeat", defaults.railSeat, positive(), "distance of each rail seat centre from the sleeper centre [m]")
            .real("profile.centreLength", defaults.centreLength, positive(), "length of the centre part at the centre height [m]")
            .real("profile.fastenerOffset", defaults.fastenerOffset, positive(),
                  "distance of the two fasteners of a rail seat from its centre, along the sleeper; the height "
                  "tapers from the inner fastener to the centre part [m]");
        return s;
    }();
    return schema;
}

namespace {

ballast::SleeperProfile readProfile(const config::Dictionary& d) {
    ballast::SleeperProfile p;
    p.length = d.real("profile.length");
    p.railSeatHeight = d.real("profile.railSeatHeight");
    p.centreHeight = d.real("profile.centreHeight");
    p.baseWidth = d.real("profile.baseWidth");
    p.topWidth = d.real("profile.topWidth");
    p.railSeat = d.real("profile.railSeat");
    p.centreLength = d.real("profile.centreLength");
    p.fastenerOffset = d.real("profile.fastenerOffset");
    return p;
}

std::vector<core::Vec3> parsePoints(const std::string& text, const std::string& where) {
    std::vector<core::Vec3> points;
    std::stringstream all(text);
    std::string item;
    while (std::getline(all, item, ';')) {
        std::istringstream in(item);
        core::Vec3 p;
        if (!(in >> p.x() >> p.y() >> p.z()))
            throw InputError(where + ": '" + item + "' is not a point 'x y z'");
        points.push_back(p);
    }
    return points;
}

} // namespace

std::pair<geometry::Solid, std::vector<core::Vec3>> readSleeper(const config::Dictionary& d,
                                                                const std::filesystem::path& caseRoot) {
    const ballast::SleeperProfile profile = readProfile(d);
    if (d.choice<bool>("sleeper.shape", {{"profile", true}, {"mesh", false}}))
        return {ballast::sleeperSolid(profile, "constant/sleeper"), ballast::fastenerPoints(profile)};
    const std::string file = d.text("sleeper.mesh");
    if (file.empty()) throw InputError("constant/sleeper: sleeper.shape is 'mesh' but sleeper.mesh names no file");
    const geometry::Solid mesh = geometry::readSolid(caseRoot / file);
    const std::string fasteners = d.text("sleeper.fasteners");
    auto points = fasteners.empty() ? ballast::fastenerPoints(profile)
                                    : parsePoints(fasteners, "constant/sleeper: sleeper.fasteners");
    const core::Vec3 shift(0, 0, -mesh.lower().z());
    for (auto& p : points) p += shift;
    return {mesh.transformed(core::Mat3::Identity(), shift), points};
}

} // namespace bdem::apps
