#pragma once
// The work folder of a simulating tool's run in progress (stages/.TOOL.work): the settings and input
// the run was started with, its latest checkpoint and whatever else the tool keeps there until its stage
// is committed, so that a killed run can be continued with -resume, bit for bit.
//
// A checkpoint is written under a temporary name, renamed, and only then named in `latest`; the one
// before is removed after that, so `latest` always names a whole one.
#include "bdem/ballast/StageCheckpoints.h"
#include "bdem/caseio/StateFile.h"
#include "bdem/core/State.h"
#include "bdem/tool/Tool.h"

#include <filesystem>
#include <map>
#include <optional>
#include <set>
#include <string>
#include <vector>

namespace bdem::apps {

class CheckpointFolder {
public:
    /// `extras`: what every checkpoint stores beside the state (the input stage's extras).
    CheckpointFolder(std::filesystem::path folder, caseio::StateExtras extras);

    /// How the run begins. With -resume and a checkpoint made with the same settings and input: that
    /// checkpoint's state, its extras in `saved`. Otherwise nothing (the run starts from its input) and
    /// the folder is made afresh, after refusing (OverwriteRefused) to delete an earlier run's checkpoint
    /// without -overwrite. A checkpoint of other settings is an InputError naming what changed; raised
    /// time limits are not (tool::resumeDifferences): they are logged and kept in raisedLimits().
    std::optional<core::State> resumeOrStart(const tool::Context& ctx, caseio::StateExtras& saved);
    /// The time limits (keys) the resumed run raised; empty when it raised none or did not resume.
    const std::set<std::string>& raisedLimits() const { return raisedLimits_; }

    /// Store `state` with the extras plus `record`'s numbers as the checkpoint after `unit` `count`
    /// (cycle 4: checkpoint_000004; an empty unit: the count alone), and make it the latest.
    template <class Record>
    void checkpoint(const char* unit, int count, const core::State& state, const Record& record) {
        std::map<std::string, std::vector<double>> numbers;
        record.store(numbers);
        checkpointNumbers(unit, count, state, numbers);
    }

    /// The same with the numbers given as they are.
    void checkpoint(const char* unit, int count, const core::State& state,
                    const std::map<std::string, std::vector<double>>& numbers) {
        checkpointNumbers(unit, count, state, numbers);
    }

    /// Write a state folder atomically (temporary name, then rename).
    static void writeFolder(const std::filesystem::path& target, const core::State& state,
                            const caseio::StateExtras& extras);

    /// Checkpoints from now on are named PREFIXcheckpoint_NNNNNN: a run of two legs (runCyclic's creep
    /// baseline, then the loaded run) counts each leg's cycles from 1 without two checkpoints sharing a
    /// name, so the latest is never overwritten in place.
    void setNamePrefix(std::string prefix) { prefix_ = std::move(prefix); }

    const std::filesystem::path& folder() const { return folder_; }
    /// The name of the checkpoint to resume from, or empty when there is none.
    std::string latest() const;

private:
    void checkpointNumbers(const char* unit, int count, const core::State& state,
                           const std::map<std::string, std::vector<double>>& numbers);
    std::string identity() const;

    std::filesystem::path folder_;
    caseio::StateExtras extras_;
    std::string prefix_;
    std::set<std::string> raisedLimits_;
    std::string identityPending_; ///< the identity with raised limits, written with the next checkpoint
};

/// The checkpoints of a tool whose stage runs as a chain of phases (packBed, placeSleeper), in its work
/// folder stages/.TOOL.work, and the checkpoint it resumes from.
class ChainCheckpoints : public ballast::StageCheckpointSink {
public:
    /// Decides, as CheckpointFolder::resumeOrStart does, whether the run resumes.
    ChainCheckpoints(const tool::Context& ctx, const std::string& tool, caseio::StateExtras inputExtras);
    /// For the library: where checkpoints go and, when resuming, the one to go on from.
    const ballast::StageCheckpoints& checkpoints() const { return checkpoints_; }
    void checkpoint(int count, const core::State& state, const ballast::CheckpointRecord& record) override;
    /// The stage is written: the work folder goes.
    void finished();

private:
    CheckpointFolder folder_;
    caseio::StateExtras saved_;
    std::optional<core::State> resumed_;
    ballast::StageCheckpoints checkpoints_;
};

} // namespace bdem::apps
