#include "bdem/base/Progress.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <utility>
#include <vector>

namespace bdem {

namespace {
double sphereStepsSoFar = 0; // the step loop runs on one thread; its inner loops are the parallel part
bool phaseTimingOn = false;
std::array<double, static_cast<std::size_t>(Phase::Count)> phaseSecondsSoFar{};
} // namespace

void setPhaseTiming(bool on) { phaseTimingOn = on; }
bool phaseTiming() { return phaseTimingOn; }
void addPhaseSeconds(Phase phase, double seconds) { phaseSecondsSoFar[static_cast<std::size_t>(phase)] += seconds; }
double phaseSeconds(Phase phase) { return phaseSecondsSoFar[static_cast<std::size_t>(phase)]; }

const char* phaseName(Phase phase) {
    switch (phase) {
    case Phase::PairForces: return "pair forces";
    case Phase::MirrorPairs: return "mirror pairs";
    case Phase::Integrate: return "gather and integrate";
    case Phase::Clumps: return "clumps";
    case Phase::Walls: return "walls";
    case Phase::Rebuild: return "neighbour rebuild";
    case Phase::Loads: return "loads";
    case Phase::Guards: return "guards and ledger";
    case Phase::Count: break;
    }
    return "?";
}

std::string phaseShares(double wallSeconds) {
    std::vector<std::pair<double, std::string>> shares;
    double inLoop = 0;
    for (std::size_t k = 0; k < phaseSecondsSoFar.size(); ++k) {
        inLoop += phaseSecondsSoFar[k];
        if (phaseSecondsSoFar[k] > 0) shares.emplace_back(phaseSecondsSoFar[k], phaseName(static_cast<Phase>(k)));
    }
    if (wallSeconds > inLoop) shares.emplace_back(wallSeconds - inLoop, "outside the step loop");
    std::stable_sort(shares.begin(), shares.end(), [](const auto& a, const auto& b) { return a.first > b.first; });
    std::string text;
    for (const auto& [seconds, name] : shares) {
        char part[96];
        std::snprintf(part, sizeof part, "%s%s %.1f %%", text.empty() ? "" : ", ", name.c_str(),
                      wallSeconds > 0 ? 100.0 * seconds / wallSeconds : 0.0);
        text += part;
    }
    return text;
}

void addSphereSteps(double sphereSteps) { sphereStepsSoFar += sphereSteps; }
double sphereStepsDone() { return sphereStepsSoFar; }

std::string formatDuration(double seconds) {
    char text[64];
    if (!std::isfinite(seconds) || seconds < 0) return "?";
    if (seconds < 60) std::snprintf(text, sizeof text, "%.1f s", seconds);
    else if (seconds < 3600) std::snprintf(text, sizeof text, "%d min %02d s", int(seconds / 60), int(seconds) % 60);
    else std::snprintf(text, sizeof text, "%d h %02d min", int(seconds / 3600), int(seconds / 60) % 60);
    return text;
}

Progress::Progress(std::string stage, double total, double interval, double alreadyDone)
    : stage_(std::move(stage)), total_(total), alreadyDone_(alreadyDone), interval_(interval),
      window_(std::max(60.0, 12.0 * interval)) {
    // a resumed run's speed starts from what it found done, at its own start
    samples_.push_back({0.0, alreadyDone});
}

void Progress::update(double done, const std::string& details, bool force) {
    updateAt(clock_.seconds(), done, details, force);
}

void Progress::updateAt(double now, double done, const std::string& details, bool force) {
    if (!force && now - lastPrint_ < interval_) return;
    lastPrint_ = now;
    while (samples_.size() > 1 && samples_[1].time <= now - window_) samples_.pop_front();
    const Sample start = samples_.front();
    samples_.push_back({now, done});
    char head[160];
    const double rate = now > start.time ? (done - start.done) / (now - start.time) : 0.0;
    if (total_ > 0) {
        const double eta = rate > 0 ? (total_ - done) / rate : INFINITY;
        // whole units as such, a part as two decimals: 0.6 of a cycle is not "1/2"
        const int decimals = done == std::floor(done) ? 0 : 2;
        if (bound_)
            std::snprintf(head, sizeof head, "%s  %.*f of at most %.0f (%.0f%%)  %.3g /s  ETA at most %s", stage_.c_str(),
                          decimals, done, total_, std::floor(100.0 * done / total_), rate, formatDuration(eta).c_str());
        else
            std::snprintf(head, sizeof head, "%s  %.*f/%.0f (%.0f%%)  %.3g /s  ETA %s", stage_.c_str(), decimals, done,
                          total_, std::floor(100.0 * done / total_), rate, formatDuration(eta).c_str());
    } else {
        std::snprintf(head, sizeof head, "%s  %.0f  %.3g /s", stage_.c_str(), done, rate);
    }
    Log::instance().line(std::string(head) + "  " + details);
}

} // namespace bdem
