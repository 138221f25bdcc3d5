#pragma once
// The shared runtime of every BallastDEM executable: common options, banner, dictionaries with -set
// overrides, the effective settings in the log, exceptions mapped to exit codes, timing and `End`.
//
// Exit codes: 0 ok, 1 input or case error, 2 numerical or internal failure, 3 refused overwrite.

#include "bdem/caseio/CaseDirectory.h"
#include "bdem/caseio/StateFile.h"
#include "bdem/core/Records.h"
#include "bdem/config/Dictionary.h"

#include <functional>
#include <map>
#include <memory>
#include <set>
#include <string>
#include <vector>

namespace bdem::tool {

/// What a tool is: its name, the stage it writes and reads, and the dictionaries it takes.
struct ToolSpec {
    std::string name;
    std::string purpose;
    std::string inputStage;  ///< natural predecessor ("" for none); -from overrides
    std::string outputStage; ///< usually the tool's name
    std::vector<const config::Schema*> dictionaries; ///< besides system/controlDict
    bool resumable = false;
    /// Read only where the case has the file, so that a case without it (a bed with no sleeper) needs
    /// none; a -set of one of their keys in such a case is an error.
    std::vector<const config::Schema*> optionalDictionaries = {};
};

/// The schema of system/controlDict, shared by all tools.
const config::Schema& controlDictSchema();

/// What a running tool sees.
class Context {
public:
    const caseio::CaseDirectory& caseDirectory() const { return *case_; }
    /// A dictionary by its file name (e.g. "system/packBedDict").
    const config::Dictionary& dictionary(const std::string& file) const;
    /// Whether the tool read `file`: always for its dictionaries, for an optional one where the case has it.
    bool hasDictionary(const std::string& file) const { return dictionaries_.count(file) > 0; }
    const config::Dictionary& control() const { return dictionary("system/controlDict"); }
    /// The stage to read: -from, else the tool's natural predecessor.
    const std::string& inputStage() const { return input_; }
    bool overwrite() const { return overwrite_; }
    bool resume() const { return resume_; }
    int threads() const { return threads_; }
    double progressInterval() const;
    /// run.stepLimit of system/controlDict: every simulation of the tool takes its step from it.
    core::StepLimit stepLimit() const;
    /// The input stage's state with this run's engine choices of system/controlDict (run.stepLimit)
    /// put over the ones it was saved with, so each tool runs at its own case's settings.
    core::State readInputState(caseio::StateExtras* extras) const;
    const ToolSpec& spec() const { return spec_; }
    /// Provenance filled in by the runtime (tool, version, command line, dictionary hashes, times); tools
    /// add their counts and results before writing the stage.
    caseio::StageInfo& stageInfo() { return info_; }
    /// Throws InputError when the input stage is missing, naming the tool that makes it.
    void requireInput() const;
    /// Every setting the run depends on, one "what = value" line each: every key of every dictionary the
    /// tool read (whether a default, the preset, the file or -set gave it), and the digest of the input
    /// stage's state files. A checkpoint keeps these lines; a resume compares them (resumeMismatch).
    std::string runIdentity() const;

private:
    friend int run(int, char**, const ToolSpec&, const std::function<void(Context&)>&);
    explicit Context(const ToolSpec& spec) : spec_(spec) {}
    const ToolSpec& spec_;
    std::unique_ptr<caseio::CaseDirectory> case_;
    std::unique_ptr<caseio::CaseLock> lock_;
    std::map<std::string, config::Dictionary> dictionaries_;
    std::string input_;
    bool overwrite_ = false, resume_ = false;
    int threads_ = 1;
    caseio::StageInfo info_;
};

/// How the identity a checkpoint recorded differs from the current one.
struct ResumeDifferences {
    /// The first difference that forbids the resume, said for a user ("system/runCyclicDict
    /// load.frequency: 20 at the checkpoint, 50 now"); empty when there is none.
    std::string refused;
    /// Time limits (keys ending in ".maxTime", named without their file) that were raised: a limit only
    /// decides when a phase that has not met its criterion gives up, so the steps before it stay the same.
    /// A lowered limit is refused: a phase done before the checkpoint might have ended earlier.
    std::set<std::string> raisedLimits;
    /// The raised limits as the log says them ("system/placeSleeperDict relax.maxTime: 2 at the checkpoint, 3 now").
    std::vector<std::string> raisedSaid;
};
ResumeDifferences resumeDifferences(const std::string& recorded, const std::string& current);

/// Run a tool: parse the command line, print the banner, read the dictionaries, call `job`, map its
/// exceptions to exit codes. Returns the exit code for main.
int run(int argc, char** argv, const ToolSpec& spec, const std::function<void(Context&)>& job);

/// The etc/ folder of the BallastDEM tree: $BDEM_DIR/etc when set (etc/bashrc sets it), else the source
/// tree the tools were built from. Presets live in etc/presets.
std::filesystem::path etcDirectory();

/// "0.1.0 (git abc1234)".
std::string versionText();

/// Current local time as ISO 8601.
std::string timestamp();

} // namespace bdem::tool
