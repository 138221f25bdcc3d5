#include "CheckpointFolder.h"

#include "bdem/base/Error.h"
#include "bdem/base/Log.h"

#include <cstdio>
#include <fstream>
#include <iterator>

namespace fs = std::filesystem;

namespace bdem::apps {

CheckpointFolder::CheckpointFolder(fs::path folder, caseio::StateExtras extras)
    : folder_(std::move(folder)), extras_(std::move(extras)) {}

std::string CheckpointFolder::latest() const {
    std::ifstream in(folder_ / "latest");
    std::string name;
    in >> name;
    return name.empty() || !fs::is_directory(folder_ / name) ? std::string() : name;
}

std::string CheckpointFolder::identity() const {
    std::ifstream in(folder_ / "identity", std::ios::binary);
    return std::string((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
}

std::optional<core::State> CheckpointFolder::resumeOrStart(const tool::Context& ctx, caseio::StateExtras& saved) {
    const std::string identityNow = ctx.runIdentity();
    const std::string found = latest();
    Log& log = Log::instance();
    if (ctx.resume() && !found.empty()) {
        const tool::ResumeDifferences differences = tool::resumeDifferences(identity(), identityNow);
        if (!differences.refused.empty())
            throw InputError("-resume: the checkpoint " + (folder_ / found).string() +
                             " was made with other settings or input (" + differences.refused +
                             "); resume with the settings it was made with, or start again with -overwrite");
        log.line("resuming from " + (folder_ / found).string());
        core::State state = caseio::readState(folder_ / found, &saved);
        raisedLimits_ = differences.raisedLimits;
        if (!raisedLimits_.empty()) {
            for (const std::string& said : differences.raisedSaid) log.line("-resume: a raised time limit, " + said);
            // The run goes on under the new limits, so a later resume compares with them; recorded with the
            // next checkpoint, once the chain has accepted the raise (PhaseChain::begin), not before.
            identityPending_ = identityNow;
        }
        return state;
    }
    if (ctx.resume()) log.line("no checkpoint to resume from in " + folder_.string() + "; starting from the beginning");
    if (!found.empty() && !ctx.overwrite())
        throw OverwriteRefused("an earlier run left the checkpoint " + (folder_ / found).string() +
                               "; it is kept. Continue it with -resume, or start again with -overwrite (which deletes it)");
    if (!found.empty()) log.line("-overwrite: deleting the earlier run's checkpoint " + found + " and starting from the beginning");
    fs::remove_all(folder_);
    fs::create_directories(folder_);
    caseio::writeFileAtomically(folder_ / "identity", identityNow);
    return std::nullopt;
}

void CheckpointFolder::checkpointNumbers(const char* unit, int count, const core::State& state,
                                         const std::map<std::string, std::vector<double>>& numbers) {
    char buffer[40];
    std::snprintf(buffer, sizeof buffer, "checkpoint_%06d", count);
    const std::string name = prefix_ + buffer;
    caseio::StateExtras extras = extras_;
    for (const auto& [key, values] : numbers) extras.numbers[key] = values;
    const std::string previous = latest();
    // before the checkpoint: one made under the raised limits must never be judged against the old ones
    if (!identityPending_.empty()) {
        caseio::writeFileAtomically(folder_ / "identity", identityPending_);
        identityPending_.clear();
    }
    writeFolder(folder_ / name, state, extras);
    caseio::writeFileAtomically(folder_ / "latest", name + "\n");
    if (!previous.empty() && previous != name) fs::remove_all(folder_ / previous);
    const std::string what = *unit ? std::string("checkpoint after ") + unit + " " : std::string("checkpoint ");
    Log::instance().line(what + std::to_string(count) + ": " + (folder_ / name).string());
}

void CheckpointFolder::writeFolder(const fs::path& target, const core::State& state, const caseio::StateExtras& extras) {
    const fs::path temp = target.string() + ".tmp";
    fs::remove_all(temp);
    caseio::writeState(temp, state, extras);
    fs::remove_all(target);
    caseio::renameStep(temp, target);
}

ChainCheckpoints::ChainCheckpoints(const tool::Context& ctx, const std::string& tool, caseio::StateExtras inputExtras)
    : folder_(ctx.caseDirectory().root() / "stages" / ("." + tool + ".work"), std::move(inputExtras)) {
    resumed_ = folder_.resumeOrStart(ctx, saved_);
    checkpoints_.sink = this;
    if (resumed_) {
        // the thread count is not part of a saved state (the results do not depend on it): the resumed run
        // takes this run's, or it would go on on one thread
        resumed_->settings.threads = ctx.threads();
        checkpoints_.resumeState = &*resumed_;
        checkpoints_.resumeRecord = &saved_.numbers;
        checkpoints_.resumeSource = (folder_.folder() / folder_.latest()).string();
        checkpoints_.raisedLimits = folder_.raisedLimits();
    }
}

void ChainCheckpoints::checkpoint(int count, const core::State& state, const ballast::CheckpointRecord& record) {
    folder_.checkpoint("", count, state, record);
}

void ChainCheckpoints::finished() { fs::remove_all(folder_.folder()); }

} // namespace bdem::apps
