#include "bdem/base/Log.h"

#include <iostream>

namespace bdem {

Log& Log::instance() {
    static Log log;
    return log;
}

void Log::openFile(const std::string& path) { file_.open(path, std::ios::app); }

void Log::line(const std::string& text) {
    if (!quiet_) std::cout << text << '\n' << std::flush;
    if (file_.is_open()) file_ << text << '\n' << std::flush;
}

} // namespace bdem
