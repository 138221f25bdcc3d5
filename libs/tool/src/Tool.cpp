#include "bdem/tool/Tool.h"

#include "bdem/base/Communicator.h"
#include "bdem/base/Error.h"
#include "bdem/base/Log.h"
#include "bdem/base/Progress.h"
#include "bdem/caseio/StateFile.h"
#include "bdem/core/Simulation.h"
#include "bdem/tool/Version.h"
#ifdef BDEM_HAVE_MPI
#include "bdem/parallel/MpiSession.h"
#endif

#include <boost/program_options.hpp>

#include <unistd.h>

#include <algorithm>
#include <fstream>
#include <iterator>
#include <limits>
#include <map>
#include <chrono>
#include <cstdlib>
#include <ctime>
#include <iomanip>
#include <optional>
#include <iostream>
#include <sstream>
#include <thread>

namespace po = boost::program_options;

namespace bdem::tool {

const config::Schema& controlDictSchema() {
    static const config::Schema schema = [] {
        config::Schema s("system/controlDict", "settings shared by every tool of the case");
        s.integer("run.seed", 1, config::closed(0, 4294967295.0),
                  "seed of every random choice (particle sizes, shapes, placement) [-]")
            .integer("run.threads", 1, config::closed(0, 1024),
                     "threads per tool; 0 uses every core; results do not depend on it [-]")
            .real("run.progressInterval", 5.0, config::positive(), "wall time between progress lines [s]")
            .real("run.gravity", 9.81, config::openRange(0, 1000),
                  "gravitational acceleration, along -z; packBed puts it into the bed, and the later tools "
                  "run with the bed's [m/s^2]")
            .text("run.preset", "none",
                  "fidelity preset: a file of etc/presets (quick, engineering, paper, test), a path relative to the "
                  "case, or none; the case's own dictionaries override it [-]")
            .choice("run.stepLimit", "bound", {"bound", "spectral"},
                    "what the automatic time step is a fraction of: bound, a bound over every neighbour "
                    "candidate (rigorous, 1.3 to 1.8 times below the real limit in a bed); spectral, the largest "
                    "eigenfrequency of the touching contacts and intact bonds with margins (doc/engine.md)");
        return s;
    }();
    return schema;
}

std::string versionText() { return std::string(BDEM_VERSION) + " (git " + BDEM_GIT_HASH + ")"; }

std::string timestamp() {
    const std::time_t now = std::chrono::system_clock::to_time_t(std::chrono::system_clock::now());
    char text[40];
    std::strftime(text, sizeof text, "%Y-%m-%dT%H:%M:%S%z", std::localtime(&now));
    return text;
}

const config::Dictionary& Context::dictionary(const std::string& file) const {
    const auto it = dictionaries_.find(file);
    if (it == dictionaries_.end()) throw Error("internal: " + spec_.name + " did not declare " + file);
    return it->second;
}

std::filesystem::path etcDirectory() {
    if (const char* dir = std::getenv("BDEM_DIR"); dir && *dir) return std::filesystem::path(dir) / "etc";
    return BDEM_SOURCE_ETC;
}

double Context::progressInterval() const { return control().real("run.progressInterval"); }

core::StepLimit Context::stepLimit() const {
    return control().choice<core::StepLimit>("run.stepLimit",
                                             {{"bound", core::StepLimit::Bound}, {"spectral", core::StepLimit::Spectral}});
}

core::State Context::readInputState(caseio::StateExtras* extras) const {
    core::State state = caseio::readState(caseDirectory().stage(inputStage()), extras);
    state.settings.stepLimit = stepLimit();
    return state;
}

void Context::requireInput() const { case_->requireStage(input_, spec_.name); }

std::string Context::runIdentity() const {
    std::string out;
    for (const auto& [file, dictionary] : dictionaries_)
        for (const auto& [key, value] : dictionary.values())
            if (key != "run.threads") // results are the same for any thread count
                out += file + " " + key + " = " + value + "\n";
    if (!input_.empty()) {
        // the input stage as its state files' manifest describes them (sizes and checksums)
        const std::filesystem::path manifest = case_->stage(input_) / "state.sums";
        std::ifstream in(manifest, std::ios::binary);
        const std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
        out += "input stage " + input_ + " = " + (bytes.empty() ? std::string("none") : config::hashBytes(bytes)) + "\n";
    }
    return out;
}

namespace {
bool isTimeLimit(const std::string& key) {
    const std::string suffix = ".maxTime";
    return key.size() > suffix.size() && key.compare(key.size() - suffix.size(), suffix.size(), suffix) == 0;
}

/// The value as a number, or NaN when it is none.
double numberOrNaN(const std::string& value) {
    char* end = nullptr;
    const double number = std::strtod(value.c_str(), &end);
    return end != value.c_str() && *end == '\0' ? number : std::numeric_limits<double>::quiet_NaN();
}
} // namespace

ResumeDifferences resumeDifferences(const std::string& recorded, const std::string& current) {
    auto split = [](const std::string& text) {
        std::map<std::string, std::string> lines;
        std::istringstream in(text);
        std::string line;
        while (std::getline(in, line)) {
            const auto eq = line.find(" = ");
            if (eq != std::string::npos) lines[line.substr(0, eq)] = line.substr(eq + 3);
        }
        return lines;
    };
    ResumeDifferences out;
    const auto then = split(recorded), now = split(current);
    for (const auto& [what, value] : now) {
        const auto it = then.find(what);
        if (it == then.end()) {
            out.refused = what + ": not recorded at the checkpoint, " + value + " now";
            return out;
        }
        if (it->second == value) continue;
        // "FILE KEY": the key is what follows the last space
        const std::string key = what.substr(what.rfind(' ') + 1);
        const std::string said = what + ": " + it->second + " at the checkpoint, " + value + " now";
        if (isTimeLimit(key) && numberOrNaN(value) > numberOrNaN(it->second)) {
            out.raisedLimits.insert(key);
            out.raisedSaid.push_back(said);
            continue;
        }
        out.refused = said + (isTimeLimit(key) ? " (a time limit may be raised on resume, not lowered)" : "");
        return out;
    }
    for (const auto& [what, value] : then)
        if (!now.count(what)) {
            out.refused = what + ": " + value + " at the checkpoint, absent now";
            return out;
        }
    return out;
}

namespace {

void printFramed(const std::string& tool, const std::string& kind, const std::string& message, int code) {
    std::ostringstream out;
    out << "\n--> " << tool << ": " << kind << "\n";
    std::istringstream lines(message);
    std::string line;
    while (std::getline(lines, line)) out << "    " << line << "\n";
    out << "    (exit code " << code << ")\n\n";
    std::cout.flush();
    std::cerr << out.str();
    std::cerr.flush();
}

// The dictionaries a preset may name: the generated defaults in etc/dictionaries, one per dictionary file.
std::vector<std::string> knownDictionaryFiles() {
    std::vector<std::string> names;
    const std::filesystem::path folder = etcDirectory() / "dictionaries";
    if (std::filesystem::is_directory(folder))
        for (const auto& entry : std::filesystem::directory_iterator(folder))
            if (entry.is_regular_file() && entry.path().filename() != "update") names.push_back(entry.path().filename());
    std::sort(names.begin(), names.end());
    return names;
}

std::optional<config::Preset> readPreset(const config::Dictionary& control, const std::filesystem::path& caseDir) {
    const std::string& name = control.text("run.preset");
    if (name == "none" || name.empty()) return std::nullopt;
    const std::filesystem::path path =
        name.find('/') == std::string::npos ? etcDirectory() / "presets" / name : caseDir / name;
    try {
        return config::Preset::read(path, name, knownDictionaryFiles());
    } catch (const InputError& e) {
        // the message names where the user wrote the name, not only the file it led to
        const std::string where = control.origin("run.preset") == "-set" ? "-set run.preset" : "system/controlDict: 'run.preset'";
        throw InputError(where + " = '" + name + "' (a preset name from etc/presets, or a file path with '/' relative to the case): " +
                         e.what());
    }
}

std::string hostName() {
    char name[256] = {0};
    if (::gethostname(name, sizeof name - 1) != 0) return "?";
    return name;
}

} // namespace

namespace {

bool asksForParallel(int argc, char** argv) {
    for (int k = 1; k < argc; ++k)
        if (std::string(argv[k]) == "-parallel" || std::string(argv[k]) == "--parallel") return true;
    return false;
}

/// Processes that mpirun says it started, from its environment (1 when not started by it).
long processesOfLauncher() {
    for (const char* name : {"OMPI_COMM_WORLD_SIZE", "PMI_SIZE"})
        if (const char* value = std::getenv(name)) return std::strtol(value, nullptr, 10);
    return 1;
}

} // namespace

int run(int argc, char** argv, const ToolSpec& spec, const std::function<void(Context&)>& job) {
    // -parallel: process 0 runs the tool, the others step its simulations with it (doc/parallel.md)
    const bool parallel = asksForParallel(argc, argv);
#ifdef BDEM_HAVE_MPI
    std::optional<parallel::MpiSession> mpi;
    if (parallel) {
        if (!parallel::launchedByMpirun()) {
            printFramed(spec.name, "input error",
                        "command line: -parallel runs the tool on the processes that mpirun starts: mpirun -np N " + spec.name +
                            " -parallel ...",
                        1);
            return 1;
        }
        mpi.emplace(argc, argv);
        if (mpi->rank() != 0) {
            try {
                core::Simulation::serveParallelSteps();
            } catch (const std::exception& e) {
                std::cerr << spec.name << " (process " << mpi->rank() << "): " << e.what() << "\n";
                parallel::MpiSession::abortAll(2);
            }
            return 0;
        }
    }
#else
    if (parallel) {
        printFramed(spec.name, "input error",
                    "command line: -parallel needs a build with MPI (Debian: apt-get install libopenmpi-dev openmpi-bin, then "
                    "configure again); this one has none",
                    1);
        return 1;
    }
#endif
    if (!parallel && processesOfLauncher() > 1) {
        printFramed(spec.name, "input error",
                    "command line: started by mpirun on " + std::to_string(processesOfLauncher()) +
                        " processes without -parallel, each would run the whole case into the same files; add -parallel",
                    1);
        return 1;
    }
    struct ReleaseHelpers {
        ~ReleaseHelpers() { core::Simulation::endParallelRun(); }
    } releaseHelpers;
    Context context(spec);
    Stopwatch clock;
    std::vector<const config::Schema*> schemas = {&controlDictSchema()};
    schemas.insert(schemas.end(), spec.dictionaries.begin(), spec.dictionaries.end());
    schemas.insert(schemas.end(), spec.optionalDictionaries.begin(), spec.optionalDictionaries.end());
    const auto isOptional = [&spec](const config::Schema* s) {
        return std::find(spec.optionalDictionaries.begin(), spec.optionalDictionaries.end(), s) !=
               spec.optionalDictionaries.end();
    };
    try {
        po::options_description options("Options");
        options.add_options()("case", po::value<std::string>()->default_value("."), "case directory")(
            "from", po::value<std::string>(),
            spec.inputStage.empty() ? "input stage" : ("input stage (default: " + spec.inputStage + ")").c_str())(
            "overwrite", "replace an existing output stage")(
            "threads", po::value<int>(), "threads (overrides run.threads of system/controlDict)")(
            "set", po::value<std::vector<std::string>>()->composing(),
            "override a dictionary key: -set section.key=value (repeatable)")(
            "printDict", po::value<std::string>()->implicit_value("all"),
            "print the commented default dictionaries (or the one named, e.g. -printDict system/controlDict)")(
            "parallel", "run on the processes of mpirun: mpirun -np N <tool> -parallel")(
            "help", "print this help")("version", "print the version");
        if (spec.resumable) options.add_options()("resume", "continue from the last checkpoint");
        po::variables_map vm;
        try {
            po::store(po::command_line_parser(argc, argv)
                          .options(options)
                          .style(po::command_line_style::unix_style | po::command_line_style::allow_long_disguise)
                          .run(),
                      vm);
            po::notify(vm);
        } catch (const po::error& e) {
            throw InputError(std::string("command line: ") + e.what() + " (" + spec.name + " -help lists the options)");
        }
        if (vm.count("help")) {
            std::cout << spec.name << ": " << spec.purpose << "\n\nUsage: " << spec.name << " [options]\n"
                      << "Reads " << (spec.inputStage.empty() ? std::string("no stage") : "stages/" + spec.inputStage)
                      << " and the dictionaries";
            for (const config::Schema* s : schemas) std::cout << " " << s->file();
            std::cout << "; writes stages/" << spec.outputStage << ".\n\n";
            // single-dash spelling is the documented one
            std::ostringstream text;
            text << options;
            std::string help = text.str();
            for (std::size_t p = help.find("  --"); p != std::string::npos; p = help.find("  --", p + 3))
                help.replace(p, 4, "  -");
            std::cout << help << "\nExit codes: 0 ok, 1 input or case error, 2 numerical or internal failure, "
                         "3 refused overwrite.\n";
            return 0;
        }
        if (vm.count("version")) {
            std::cout << spec.name << " " << versionText() << "\n";
            return 0;
        }
        if (vm.count("printDict")) {
            const std::string which = vm["printDict"].as<std::string>();
            bool found = false;
            for (const config::Schema* s : schemas)
                if (which == "all" || which == s->file()) {
                    std::cout << s->commentedDefaults() << (which == "all" ? "\n" : "");
                    found = true;
                }
            if (!found) {
                std::string names;
                for (const config::Schema* s : schemas) names += " " + s->file();
                throw InputError("-printDict: '" + which + "' is not a dictionary of " + spec.name + "; it reads" + names);
            }
            return 0;
        }

        std::string commandLine;
        for (int k = 0; k < argc; ++k) {
        if (k) commandLine += ' ';
        commandLine += argv[k];
    }
        const std::vector<std::string> overrides =
            vm.count("set") ? vm["set"].as<std::vector<std::string>>() : std::vector<std::string>{};

        context.case_ = std::make_unique<caseio::CaseDirectory>(vm["case"].as<std::string>());
        context.input_ = vm.count("from") ? vm["from"].as<std::string>() : spec.inputStage;
        context.overwrite_ = vm.count("overwrite") > 0;
        context.resume_ = vm.count("resume") > 0;

        Log& log = Log::instance();
        log.line("/*---------------------------------------------------------------------------*\\");
        log.line("  BallastDEM " + versionText() + "   " + spec.name + ": " + spec.purpose);
        log.line("  case: " + context.case_->root().string() + "   host: " + hostName() + "   pid: " +
                 std::to_string(::getpid()) + "   date: " + timestamp());
        log.line("  command: " + commandLine);
        log.line("\\*---------------------------------------------------------------------------*/");
        context.lock_ = std::make_unique<caseio::CaseLock>(*context.case_, spec.name);
        if (!context.lock_->note().empty()) log.line(context.lock_->note());
        for (const std::string& line : caseio::recoverInterruptedCommits(*context.case_)) log.line(line);

        // every -set must name a key of one of the dictionaries the tool reads in this case
        const auto isRead = [&](const config::Schema* s) {
            return !isOptional(s) || std::filesystem::exists(context.case_->root() / s->file());
        };
        for (const std::string& text : overrides) {
            const auto [name, value] = config::splitOverride(text, "-set");
            bool known = false;
            const config::Schema* absentOwner = nullptr;
            std::string nearest;
            std::size_t nearestDistance = SIZE_MAX;
            for (const config::Schema* s : schemas) {
                if (!isRead(s)) {
                    if (s->find(name)) absentOwner = s;
                    continue;
                }
                known = known || s->find(name);
                const std::string candidate = s->nearest(name);
                if (!candidate.empty() && config::editDistance(name, candidate) < nearestDistance) {
                    nearest = candidate;
                    nearestDistance = config::editDistance(name, candidate);
                }
            }
            if (!known && absentOwner)
                throw InputError("-set: '" + name + "' is a key of " + absentOwner->file() + ", which " + spec.name +
                                 " reads only where the case has it, and this case has none");
            if (!known) {
                throw InputError("-set: unknown key '" + name + "' for " + spec.name +
                                 (nearest.empty() ? "" : "; nearest in its dictionaries: '" + nearest + "'") +
                                 " (-printDict lists every key)");
            }
        }
        log.line("Effective settings:");
        std::optional<config::Preset> preset;
        for (const config::Schema* s : schemas) {
            if (!isRead(s)) continue;
            const bool isControl = s == &controlDictSchema();
            auto d = config::Dictionary::read(*s, context.case_->root(), overrides, isControl,
                                              preset ? &*preset : nullptr);
            if (isControl) {
                preset = readPreset(d, context.case_->root());
                // read again under the preset it names: a preset may set the other run keys
                if (preset) d = config::Dictionary::read(*s, context.case_->root(), overrides, true, &*preset);
                if (preset) {
                    log.line("  preset '" + preset->name() + "': " + preset->path().string());
                    context.info_.set("preset", preset->name() + " (" + preset->path().string() + ", hash " +
                                                    preset->hash() + ")");
                }
            }
            log.line(d.effectiveSettings());
            context.info_.set("dictionary " + s->file(), d.fileHash());
            context.dictionaries_.emplace(s->file(), std::move(d));
        }
        long threads = context.control().integer("run.threads");
        if (vm.count("threads")) {
            threads = vm["threads"].as<int>();
            if (threads < 0 || threads > 1024) throw InputError("command line", "-threads", std::to_string(threads), "[0, 1024]");
        }
        if (threads == 0) threads = std::max(1u, std::thread::hardware_concurrency());
        context.threads_ = static_cast<int>(threads);

        if (!spec.outputStage.empty() && std::filesystem::exists(context.case_->stage(spec.outputStage)) &&
            !context.overwrite_ && !context.resume_)
            throw OverwriteRefused("the stage '" + context.case_->stage(spec.outputStage).string() +
                                   "' exists and is left as it is; run with -overwrite to replace it");
        if (!context.input_.empty()) context.requireInput();

        context.info_.set("tool", spec.name);
        context.info_.set("version", versionText());
        context.info_.set("stateFormat", std::to_string(caseio::stateFormatVersion()));
        context.info_.set("commandLine", commandLine);
        context.info_.set("inputStage", context.input_.empty() ? "none" : context.input_);
        context.info_.set("threads", std::to_string(context.threads_));
        context.info_.set("start", timestamp());
        const int processes = parallelCommunicator() ? parallelCommunicator()->size() : 1;
        context.info_.set("processes", std::to_string(processes));
        log.line("Threads: " + std::to_string(context.threads_) + (processes > 1 ? " on each of " + std::to_string(processes) + " processes" : "") + "\n");

        setPhaseTiming(true);
        job(context);

        std::ostringstream cost;
        cost << " (" << std::fixed << std::setprecision(1) << clock.seconds() << " s), " << std::defaultfloat
             << std::setprecision(4) << sphereStepsDone() << " sphere-steps";
        log.line("\n" + spec.name + " finished in " + formatDuration(clock.seconds()) + " wall time" + cost.str());
        if (sphereStepsDone() > 0) log.line("Time per phase: " + phaseShares(clock.seconds()));
        if (processes > 1) {
            const core::ParallelTraffic& t = core::parallelTraffic();
            std::ostringstream messages;
            messages << std::setprecision(3) << "Messages of process 0: " << t.stepSeconds << " s in the exchanges of "
                     << t.steps << " steps (" << t.stepBytes / std::max<double>(1.0, static_cast<double>(t.steps)) * 1e-3
                     << " kB a step), " << t.shareSeconds << " s in " << t.shares << " rounds of the whole state, "
                     << t.replicaSeconds << " s sending the state out and back at " << t.calls << " step() calls ("
                     << t.replicaBytes * 1e-6 << " MB)";
            log.line(messages.str());
        }
        log.line("End");
        return 0;
    } catch (const OverwriteRefused& e) {
        printFramed(spec.name, "refused to overwrite", e.what(), 3);
        return 3;
    } catch (const InputError& e) {
        printFramed(spec.name, "input error", e.what(), 1);
        return 1;
    } catch (const NumericalError& e) {
        printFramed(spec.name, "numerical failure", e.what(), 2);
        return 2;
    } catch (const std::exception& e) {
        printFramed(spec.name, "internal failure", e.what(), 2);
        return 2;
    }
}

} // namespace bdem::tool
