#pragma once
// A minimal logger: every line goes to stdout and, once a log file is opened, to that file too.

#include <chrono>
#include <fstream>
#include <string>

namespace bdem {

class Log {
public:
    /// The process-wide log.
    static Log& instance();

    /// Mirror every later line into this file (appended).
    void openFile(const std::string& path);
    /// Print one line (a newline is added).
    void line(const std::string& text);
    /// Silence stdout (tests); the file mirror stays.
    void setQuiet(bool quiet) { quiet_ = quiet; }

private:
    std::ofstream file_;
    bool quiet_ = false;
};

/// Wall-clock stopwatch in seconds.
class Stopwatch {
public:
    Stopwatch() : start_(std::chrono::steady_clock::now()) {}
    double seconds() const {
        return std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
    }
    void restart() { start_ = std::chrono::steady_clock::now(); }

private:
    std::chrono::steady_clock::time_point start_;
};

} // namespace bdem
