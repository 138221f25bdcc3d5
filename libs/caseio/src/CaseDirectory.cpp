#include "bdem/caseio/CaseDirectory.h"

#include "bdem/base/Error.h"

#include <signal.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <sstream>

namespace bdem::caseio {

fs::path hiddenSibling(const fs::path& path, const std::string& suffix) {
    std::string name = ".";
    name += path.filename().string();
    name += suffix;
    name += std::to_string(::getpid());
    return path.parent_path() / name;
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
    fs::rename(temp, path);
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
    if (!hasStage(name))
        throw InputError(reader + ": the input stage '" + name + "' is missing in '" + (root_ / "stages").string() +
                         "'; run the tool that makes it first (" + name + ") or name another with -from");
}

StageWriter::StageWriter(const CaseDirectory& c, const std::string& name, bool overwrite)
    : final_(c.stage(name)) {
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
            if (pid > 0 && ::kill(static_cast<pid_t>(pid), 0) != 0 && errno == ESRCH) fs::remove_all(entry.path());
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

void StageWriter::commit(const StageInfo& info) {
    writeFileAtomically(temp_ / "stageInfo", info.text());
    // Swap in two renames; a crash between them leaves the old stage under .old, never a partial one.
    const fs::path old = hiddenSibling(final_, ".old-");
    const bool replacing = fs::exists(final_);
    if (replacing) fs::rename(final_, old);
    fs::rename(temp_, final_);
    if (replacing) fs::remove_all(old);
    committed_ = true;
}

} // namespace bdem::caseio
