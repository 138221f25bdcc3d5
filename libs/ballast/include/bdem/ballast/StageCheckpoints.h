#pragma once
// Checkpoints of the stages that run as a chain of phases to the ratio criterion (packBed, placeSleeper,
// voidSleeper): where they go and the checkpoint a run resumes from. A checkpoint is a State and a record
// of numbers (the phases done, where the one in progress stood, the stage's own values); the library
// makes and reads them, the tool stores them (applications/common/CheckpointFolder).

#include "bdem/core/State.h"

#include <map>
#include <set>
#include <string>
#include <vector>

namespace bdem::ballast {

using CheckpointRecord = std::map<std::string, std::vector<double>>;

/// Receives a stage's checkpoints.
class StageCheckpointSink {
public:
    virtual ~StageCheckpointSink() = default;
    /// The `count`-th checkpoint of the run (1, 2, ...; a resumed run goes on counting).
    virtual void checkpoint(int count, const core::State& state, const CheckpointRecord& record) = 0;
};

struct StageCheckpoints {
    StageCheckpointSink* sink = nullptr;        ///< none: the run takes the same path and stores nothing
    const core::State* resumeState = nullptr;   ///< with resumeRecord: the checkpoint to go on from
    const CheckpointRecord* resumeRecord = nullptr;
    std::string resumeSource;                   ///< where it was read, for errors
    /// The time limits (keys such as "relax.maxTime") raised since the checkpoint: a phase done before it
    /// that ended at such a limit would have gone on (PhaseChain::begin refuses to skip it).
    std::set<std::string> raisedLimits;
};

} // namespace bdem::ballast
