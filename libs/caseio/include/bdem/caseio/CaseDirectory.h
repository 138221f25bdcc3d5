#pragma once
// The case directory: stages written through a temporary folder that is renamed on success, atomic file
// writes, CSV tables with units, and the provenance record of each stage.

#include <filesystem>
#include <map>
#include <string>
#include <vector>

namespace bdem::caseio {

namespace fs = std::filesystem;

/// "<folder>/.<name><suffix><pid>": a hidden temporary beside `path` that no tool reads.
fs::path hiddenSibling(const fs::path& path, const std::string& suffix);

/// Every rename by which the case writers publish a file or a stage. It lets a test stop the process
/// with SIGKILL just before the Nth rename (environment BDEM_KILL_AT_RENAME=N) and list them
/// (BDEM_RENAME_TRACE=FILE appends "N target" lines), so the kill battery drives the product's own path.
void renameStep(const fs::path& from, const fs::path& to);

/// Write `content` to `path` through a temporary file in the same folder, then rename: readers see the
/// old file or the new one, never a part.
void writeFileAtomically(const fs::path& path, const std::string& content);

/// A column of a CSV table: quantity name and SI unit ("-" for none).
struct Column {
    std::string name, unit;
};

/// A CSV table whose header line names every quantity with its unit: "time [s],load [N]".
class CsvTable {
public:
    explicit CsvTable(std::vector<Column> columns) : columns_(std::move(columns)) {}
    void addRow(const std::vector<double>& values);
    std::size_t rows() const { return rows_; }
    std::string text() const;
    void write(const fs::path& path) const { writeFileAtomically(path, text()); }

private:
    std::vector<Column> columns_;
    std::string body_;
    std::size_t rows_ = 0;
};

/// Key-value provenance of a stage (stageInfo), kept in insertion order.
class StageInfo {
public:
    void set(const std::string& key, const std::string& value);
    const std::string* get(const std::string& key) const;
    std::string text() const;
    static StageInfo read(const fs::path& file);

private:
    std::vector<std::pair<std::string, std::string>> entries_;
};

/// Paths of one case.
class CaseDirectory {
public:
    explicit CaseDirectory(fs::path root);
    const fs::path& root() const { return root_; }
    fs::path stage(const std::string& name) const { return root_ / "stages" / name; }
    fs::path postProcessing(const std::string& tool) const { return root_ / "postProcessing" / tool; }
    bool hasStage(const std::string& name) const;
    /// Throws InputError naming the missing stage and the tool that makes it.
    void requireStage(const std::string& name, const std::string& reader) const;

private:
    fs::path root_;
};

/// The case is written by one tool at a time: the lock file stages/.lock names the holder's pid, host and
/// tool. A second writer gets an InputError naming them; a lock left by a process that is gone (same
/// host) is taken over, and the constructor says so in `note`. Released when destroyed.
class CaseLock {
public:
    CaseLock(const CaseDirectory& c, const std::string& tool);
    ~CaseLock();
    CaseLock(const CaseLock&) = delete;
    CaseLock& operator=(const CaseLock&) = delete;
    const std::string& note() const { return note_; }

private:
    fs::path file_;
    std::string note_;
};

/// Completes or rolls back the stage commits that a kill interrupted (StageWriter::commit renames the
/// old stage aside, then the new one in): a complete new stage whose old one was set aside is put in
/// place, an old stage without a complete successor is put back, and what a finished commit or an
/// unfinished run left is removed. Only leftovers of processes that are gone are touched. Then every committed stage whose
/// postProcessing copy is missing or belongs to another commit has it copied again. Returns one line per
/// action.
std::vector<std::string> recoverInterruptedCommits(const CaseDirectory& c);

/// The commit id of a stage: its stageInfoChecksum (empty when it has none).
std::string stageCommitId(const fs::path& stageFolder);

/// postProcessing/<tool> is a copy of the committed stage's postProcessing folder plus a file `commit` that
/// names the stage and its commit id; a reader compares that id with the stage's to know the results are
/// the committed stage's and not what an interrupted run left. Replaced as a whole (two renames).
void publishReports(const fs::path& stageFolder, const fs::path& target);

/// The commit id recorded in postProcessing/<tool>/commit (empty when there is none).
std::string publishedCommitId(const fs::path& reportsFolder);

/// Checks a committed stage against the checksums its stageInfo recorded at commit (every file of the
/// stage, and stageInfo's own lines); throws InputError naming the damaged, missing or added file.
void verifyStage(const fs::path& stageFolder);

/// Writes a stage into stages/.<name>.partial-<pid>, renamed to stages/<name> by commit(), which then
/// publishes its reports as postProcessing/<name>. If the writer
/// is destroyed without commit (an exception, a kill), the partial folder is removed (or, after a kill,
/// left under its temporary name, which no tool reads). An existing stage is refused (OverwriteRefused)
/// unless overwrite is set; it is replaced only at commit.
class StageWriter {
public:
    StageWriter(const CaseDirectory& c, const std::string& name, bool overwrite);
    ~StageWriter();
    StageWriter(const StageWriter&) = delete;
    StageWriter& operator=(const StageWriter&) = delete;

    const fs::path& folder() const { return temp_; }
    /// Where the tool writes its CSV tables and plots: inside the stage, so they commit with it (and are
    /// covered by its checksums); commit() then publishes them as postProcessing/<name>.
    fs::path reports() const { return temp_ / "postProcessing"; }
    void commit(const StageInfo& info);

private:
    fs::path final_, temp_, published_;
    bool committed_ = false;
};

} // namespace bdem::caseio
