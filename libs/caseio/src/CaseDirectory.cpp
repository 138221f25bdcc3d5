#include "bdem/caseio/CaseDirectory.h"

#include "bdem/base/Checksum.h"
#include "bdem/base/Error.h"

#include <fcntl.h>
#include <signal.h>
#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <cstdio>
#include <cstdlib>
#include <algorithm>
#include <fstream>
#include <iterator>
#include <map>
#include <sstream>

namespace bdem::caseio {

fs::path hiddenSibling(const fs::path& path, const std::string& suffix) {
    std::string name = ".";
    name += path.filename().string();
    name += suffix;
    name += std::to_string(::getpid());
    return path.parent_path() / name;
}

void renameStep(const fs::path& from, const fs::path& to) {
    static std::atomic<long> renames{0};
    const long n = ++renames;
    if (const char* trace = std::getenv("BDEM_RENAME_TRACE")) std::ofstream(trace, std::ios::app) << n << ' ' << to.string() << '\n';
    if (const char* killAt = std::getenv("BDEM_KILL_AT_RENAME"); killAt && std::strtol(killAt, nullptr, 10) == n) ::raise(SIGKILL);
    fs::rename(from, to);
}

void writeFileAtomically(const fs::path& path, const std::string& content) {
    if (!path.parent_path().empty()) fs::create_directories(path.parent_path());
    const fs::path temp = hiddenSibling(path, ".tmp-");
    {
        std::ofstream out(temp, std::ios::binary | std::ios::trunc);
        out << content;
        out.flush();
        if (!out) throw Error("cannot write '" + temp.string() + "' (disk full or no permission?)");
    }
    renameStep(temp, path);
}

void CsvTable::addRow(const std::vector<double>& values) {
    if (values.size() != columns_.size())
        throw Error("internal: CSV row has " + std::to_string(values.size()) + " values for " +
                    std::to_string(columns_.size()) + " columns");
    for (std::size_t k = 0; k < values.size(); ++k) {
        if (k) body_ += ',';
        body_ += formatNumber(values[k]);
    }
    body_ += "\n";
    ++rows_;
}

std::string CsvTable::text() const {
    std::string header;
    for (std::size_t k = 0; k < columns_.size(); ++k)
        header += (k ? "," : "") + columns_[k].name + " [" + columns_[k].unit + "]";
    return header + "\n" + body_;
}

void StageInfo::set(const std::string& key, const std::string& value) {
    for (auto& [k, v] : entries_)
        if (k == key) {
            v = value;
            return;
        }
    entries_.emplace_back(key, value);
}

const std::string* StageInfo::get(const std::string& key) const {
    for (const auto& [k, v] : entries_)
        if (k == key) return &v;
    return nullptr;
}

std::string StageInfo::text() const {
    std::string out = "# provenance of this stage: which tool made it, from what, when\n";
    for (const auto& [k, v] : entries_) {
        std::string oneLine = v;
        for (char& c : oneLine)
            if (c == '\n') c = ' ';
        out += k + " = " + oneLine + "\n";
    }
    return out;
}

StageInfo StageInfo::read(const fs::path& file) {
    std::ifstream in(file);
    if (!in) throw InputError("stage: cannot read '" + file.string() + "'");
    StageInfo info;
    std::string line;
    while (std::getline(in, line)) {
        if (line.empty() || line[0] == '#') continue;
        const auto eq = line.find(" = ");
        if (eq == std::string::npos) continue;
        info.set(line.substr(0, eq), line.substr(eq + 3));
    }
    return info;
}

CaseDirectory::CaseDirectory(fs::path root) : root_(std::move(root)) {
    if (!fs::is_directory(root_))
        throw InputError("case directory '" + root_.string() + "' does not exist (give it with -case DIR)");
}

bool CaseDirectory::hasStage(const std::string& name) const { return fs::is_regular_file(stage(name) / "stageInfo"); }

void CaseDirectory::requireStage(const std::string& name, const std::string& reader) const {
    if (fs::is_directory(stage(name)) && !hasStage(name))
        throw InputError(reader + ": the input stage file '" + (stage(name) / "stageInfo").string() +
                         "' is missing: the stage is damaged or was not written by a BallastDEM tool; run " + name +
                         " again (or name another stage with -from)");
    if (!hasStage(name))
        throw InputError(reader + ": the input stage '" + name + "' is missing in '" + (root_ / "stages").string() +
                         "'; run the tool that makes it first (" + name + ") or name another with -from");
}

namespace {
/// The process of this host has ended: there is no such process, or it is a zombie. A tool killed
/// together with its parent script stays a zombie until init collects it, which can take a while, and
/// a zombie holds nothing.
bool processGone(long pid) {
    if (pid <= 0) return false;
    if (::kill(static_cast<pid_t>(pid), 0) != 0) return errno == ESRCH;
    std::ifstream stat("/proc/" + std::to_string(pid) + "/stat");
    std::string line;
    std::getline(stat, line);
    // "pid (name) state ...": the name may hold spaces and parentheses, the state follows the last ')'
    const std::size_t close = line.rfind(')');
    return close != std::string::npos && close + 2 < line.size() && line[close + 2] == 'Z';
}
} // namespace

StageWriter::StageWriter(const CaseDirectory& c, const std::string& name, bool overwrite)
    : final_(c.stage(name)), published_(c.postProcessing(name)) {
    if (fs::exists(final_) && !overwrite)
        throw OverwriteRefused("the stage '" + final_.string() +
                               "' exists; it is left as it is. Run with -overwrite to replace it");
    temp_ = hiddenSibling(final_, ".partial-");
    // A run that was killed left its partial folder behind; clear those whose writer is gone.
    const std::string prefix = "." + name + ".partial-";
    if (fs::is_directory(final_.parent_path()))
        for (const auto& entry : fs::directory_iterator(final_.parent_path())) {
            const std::string file = entry.path().filename().string();
            if (file.rfind(prefix, 0) != 0) continue;
            const long pid = std::strtol(file.c_str() + prefix.size(), nullptr, 10);
            if (processGone(pid)) fs::remove_all(entry.path());
        }
    fs::remove_all(temp_);
    fs::create_directories(temp_);
}

StageWriter::~StageWriter() {
    if (!committed_) {
        std::error_code ignored;
        fs::remove_all(temp_, ignored);
    }
}

namespace {
constexpr const char* kSelfChecksum = "stageInfoChecksum = ";

/// Every file of a stage but stageInfo, as paths relative to the stage, in a fixed order.
std::vector<std::string> stageFiles(const fs::path& folder) {
    std::vector<std::string> files;
    for (const auto& entry : fs::recursive_directory_iterator(folder))
        if (entry.is_regular_file() && entry.path().filename() != "stageInfo")
            files.push_back(fs::relative(entry.path(), folder).generic_string());
    std::sort(files.begin(), files.end());
    return files;
}

std::string hex64(std::uint64_t value) {
    char text[17];
    std::snprintf(text, sizeof text, "%016llx", static_cast<unsigned long long>(value));
    return text;
}
} // namespace

namespace {

std::string thisHost() {
    char name[256] = {};
    ::gethostname(name, sizeof name - 1);
    return name;
}

/// A stage folder holds a whole stage once its stageInfo verifies.
bool completeStage(const fs::path& folder) {
    if (!fs::is_regular_file(folder / "stageInfo")) return false;
    try {
        verifyStage(folder);
        return true;
    } catch (const InputError&) {
        return false;
    }
}
} // namespace

CaseLock::CaseLock(const CaseDirectory& c, const std::string& tool) : file_(c.root() / "stages" / ".lock") {
    fs::create_directories(file_.parent_path());
    const std::string me = std::to_string(::getpid()) + " " + thisHost() + " " + tool + "\n";
    for (int attempt = 0; attempt < 2; ++attempt) {
        const int fd = ::open(file_.c_str(), O_WRONLY | O_CREAT | O_EXCL, 0644);
        if (fd >= 0) {
            const ssize_t written = ::write(fd, me.data(), me.size());
            ::close(fd);
            if (written != static_cast<ssize_t>(me.size())) throw Error("cannot write the case lock '" + file_.string() + "'");
            return;
        }
        std::ifstream in(file_);
        long pid = 0;
        std::string host, holder;
        in >> pid >> host >> holder;
        if (host == thisHost() && processGone(pid)) {
            note_ = "took over the case lock of " + holder + " (pid " + std::to_string(pid) + "), which is gone";
            fs::remove(file_);
            continue;
        }
        throw InputError("the case '" + c.root().string() + "' is being written by " + (holder.empty() ? "another tool" : holder) +
                         " (pid " + std::to_string(pid) + " on " + host + "; lock " + file_.string() +
                         "); wait for it to end, or remove the lock if that process is gone");
    }
    throw InputError("cannot take the case lock '" + file_.string() + "'");
}

CaseLock::~CaseLock() {
    std::error_code ignored;
    fs::remove(file_, ignored);
}

std::vector<std::string> recoverInterruptedCommits(const CaseDirectory& c) {
    std::vector<std::string> done;
    const fs::path stages = c.root() / "stages";
    if (!fs::is_directory(stages)) return done;
    // leftovers: .<name>.old-<pid> (the old stage set aside) and .<name>.partial-<pid> (the new one)
    struct Leftover {
        fs::path old, partial;
    };
    std::map<std::string, Leftover> byStage;
    for (const auto& entry : fs::directory_iterator(stages)) {
        const std::string file = entry.path().filename().string();
        for (const std::string marker : {".old-", ".partial-"}) {
            const auto at = file.rfind(marker);
            if (file.empty() || file[0] != '.' || at == std::string::npos) continue;
            if (!processGone(std::strtol(file.c_str() + at + marker.size(), nullptr, 10))) continue;
            Leftover& l = byStage[file.substr(1, at - 1)];
            (marker == ".old-" ? l.old : l.partial) = entry.path();
        }
    }
    for (const auto& [name, l] : byStage) {
        const fs::path stage = stages / name;
        if (l.old.empty()) { // a partial alone is a write that never reached its commit
            fs::remove_all(l.partial);
            done.push_back("stage " + name + ": removed what an unfinished run left (" + l.partial.filename().string() + ")");
            continue;
        }
        if (fs::exists(stage)) {
            fs::remove_all(l.old);
            done.push_back("stage " + name + ": removed the old copy that a finished commit left (" + l.old.filename().string() + ")");
        } else if (!l.partial.empty() && completeStage(l.partial)) {
            renameStep(l.partial, stage);
            fs::remove_all(l.old);
            done.push_back("stage " + name + ": completed a commit that was interrupted between its renames");
        } else {
            renameStep(l.old, stage);
            done.push_back("stage " + name + ": rolled back a commit that was interrupted before its new stage was whole");
        }
    }
    // postProcessing: the committed stage is the truth; what an interrupted publish left is dropped
    const fs::path reports = c.root() / "postProcessing";
    if (fs::is_directory(reports))
        for (const auto& entry : fs::directory_iterator(reports)) {
            const std::string file = entry.path().filename().string();
            for (const std::string marker : {".old-", ".partial-"}) {
                const auto at = file.rfind(marker);
                if (file[0] == '.' && at != std::string::npos &&
                    processGone(std::strtol(file.c_str() + at + marker.size(), nullptr, 10)))
                    fs::remove_all(entry.path());
            }
        }
    for (const auto& entry : fs::directory_iterator(stages)) {
        const std::string name = entry.path().filename().string();
        if (name[0] == '.' || !fs::is_directory(entry.path() / "postProcessing")) continue;
        const std::string id = stageCommitId(entry.path());
        if (id.empty() || publishedCommitId(c.postProcessing(name)) == id) continue;
        publishReports(entry.path(), c.postProcessing(name));
        done.push_back("postProcessing/" + name + ": copied again from the committed stage (its results were missing or "
                       "belonged to another run)");
    }
    return done;
}

void verifyStage(const fs::path& folder) {
    const fs::path file = folder / "stageInfo";
    std::ifstream in(file, std::ios::binary);
    if (!in) throw InputError("stage '" + folder.string() + "' has no stageInfo");
    const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    const auto at = text.find(std::string("\n") + kSelfChecksum);
    if (at == std::string::npos)
        throw InputError("'" + file.string() + "' has no " + std::string(kSelfChecksum).substr(0, 17) +
                         ": the stage was written by an earlier BallastDEM or is damaged; run the tool that made it again");
    const std::string body = text.substr(0, at + 1);
    const auto lineEnd = text.find('\n', at + 1);
    const std::string recorded = text.substr(at + 1 + std::string(kSelfChecksum).size(),
                                             (lineEnd == std::string::npos ? text.size() : lineEnd) - at - 1 -
                                                 std::string(kSelfChecksum).size());
    if (recorded != hex64(checksum64(body))) throw InputError("'" + file.string() + "' is damaged (its checksum does not match)");
    // after the checksum only the record of a branch (etc/RunFunctions' branchCase) may follow
    std::istringstream after(lineEnd == std::string::npos ? std::string() : text.substr(lineEnd + 1));
    std::string line;
    while (std::getline(after, line))
        if (!line.empty() && line.rfind("branchedFrom = ", 0) != 0)
            throw InputError("'" + file.string() + "' is damaged: a line after its checksum: '" + line + "'");
    std::map<std::string, std::string> expected;
    std::istringstream lines(body);
    while (std::getline(lines, line))
        if (line.rfind("checksum ", 0) == 0) {
            const auto eq = line.find(" = ");
            if (eq != std::string::npos) expected[line.substr(9, eq - 9)] = line.substr(eq + 3);
        }
    for (const std::string& name : stageFiles(folder)) {
        const auto it = expected.find(name);
        if (it == expected.end())
            throw InputError("stage '" + folder.string() + "': '" + name + "' was not part of the stage when it was written");
        if (fileDigest(folder / name) != it->second)
            throw InputError("stage file '" + (folder / name).string() +
                             "' is damaged: its size or checksum differs from what stageInfo recorded; run the tool that "
                             "made it again");
        expected.erase(it);
    }
    if (!expected.empty())
        throw InputError("stage file '" + (folder / expected.begin()->first).string() + "' is missing");
}

namespace {
/// The stageInfoChecksum line of a key-value file (stageInfo, or the `commit` of published results).
std::string recordedCommitId(const fs::path& file) {
    if (!fs::is_regular_file(file)) return {};
    const StageInfo info = StageInfo::read(file);
    const std::string* id = info.get("stageInfoChecksum");
    return id ? *id : std::string();
}

/// Puts `fresh` at `target` in two renames (the old one aside, the new one in), then drops the old one;
/// a kill between them leaves both under names recoverInterruptedCommits knows.
void swapIn(const fs::path& fresh, const fs::path& target) {
    const fs::path old = hiddenSibling(target, ".old-");
    const bool replacing = fs::exists(target);
    if (replacing) renameStep(target, old);
    renameStep(fresh, target);
    if (replacing) fs::remove_all(old);
}
} // namespace

void StageWriter::commit(const StageInfo& given) {
    StageInfo info = given;
    for (const std::string& name : stageFiles(temp_)) info.set("checksum " + name, fileDigest(temp_ / name));
    const std::string body = info.text();
    writeFileAtomically(temp_ / "stageInfo", body + kSelfChecksum + hex64(checksum64(body)) + "\n");
    // a crash between the two renames leaves the old stage under .old, never a partial one in its place
    swapIn(temp_, final_);
    committed_ = true;
    publishReports(final_, published_);
}


std::string stageCommitId(const fs::path& stageFolder) { return recordedCommitId(stageFolder / "stageInfo"); }

std::string publishedCommitId(const fs::path& reportsFolder) { return recordedCommitId(reportsFolder / "commit"); }

void publishReports(const fs::path& stageFolder, const fs::path& target) {
    const fs::path temp = hiddenSibling(target, ".partial-");
    fs::remove_all(temp);
    fs::create_directories(temp);
    // copies, not links: a results file edited in place must not change the stage under its checksum
    if (fs::is_directory(stageFolder / "postProcessing"))
        fs::copy(stageFolder / "postProcessing", temp, fs::copy_options::recursive);
    {
        std::ofstream commit(temp / "commit");
        commit << "# these results are the postProcessing folder of this commit of the stage\n"
               << "stage = stages/" << stageFolder.filename().string() << "\n"
               << "stageInfoChecksum = " << stageCommitId(stageFolder) << "\n";
        if (!commit) throw Error("cannot write '" + (temp / "commit").string() + "'");
    }
    swapIn(temp, target);
}

} // namespace bdem::caseio
