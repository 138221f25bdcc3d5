#include "bdem/caseio/Plot.h"

#include "bdem/base/Error.h"
#include "bdem/base/Log.h"
#include "bdem/caseio/CaseDirectory.h"

#include <cstdlib>
#include <sstream>

namespace bdem::caseio {

namespace {
std::string quoted(const std::string& s) {
    std::string out = "\"";
    for (char c : s) {
        if (c == '"' || c == '\\') out += '\\';
        out += c;
    }
    return out + "\"";
}
} // namespace

bool plotPng(const std::filesystem::path& png, const PlotSpec& spec) {
    std::ostringstream gp;
    gp << "set terminal pngcairo size 1000,700 font 'sans,12'\n"
       << "set output " << quoted(png.filename().string()) << "\n"
       << "set title " << quoted(spec.title) << "\nset xlabel " << quoted(spec.xLabel) << "\nset ylabel "
       << quoted(spec.yLabel) << "\nset grid\nset key left top\n";
    if (spec.logX) gp << "set logscale x\n";
    for (std::size_t k = 0; k < spec.series.size(); ++k) {
        const PlotSeries& s = spec.series[k];
        gp << "$d" << k << " << EOD\n";
        for (std::size_t p = 0; p < s.x.size(); ++p) {
            gp << formatNumber(s.x[p]);
            if (s.style == "band") gp << " " << formatNumber(s.yLow[p]) << " " << formatNumber(s.yHigh[p]) << "\n";
            else gp << " " << formatNumber(s.y[p]) << "\n";
        }
        gp << "EOD\n";
    }
    gp << "plot ";
    for (std::size_t k = 0; k < spec.series.size(); ++k) {
        const PlotSeries& s = spec.series[k];
        if (k) gp << ", ";
        if (s.style == "band")
            gp << "$d" << k << " using 1:2:3 with filledcurves fs transparent solid 0.2 title " << quoted(s.title);
        else gp << "$d" << k << " using 1:2 with " << s.style << " lw 2 title " << quoted(s.title);
    }
    gp << "\n";
    const fs::path script = png.string() + ".gp";
    std::string text = gp.str();
    writeFileAtomically(script, text);
    if (std::system("command -v gnuplot >/dev/null 2>&1") != 0) {
        Log::instance().line("note: gnuplot not found; " + png.string() + " not drawn (the data is in the CSV; "
                             "install gnuplot-nox)");
        return false;
    }
    // run where the PNG goes, so the kept script names it relative to itself
    const std::string command = "cd " + quoted(fs::absolute(png).parent_path().string()) + " && gnuplot " +
                                quoted(script.filename().string()) + " >/dev/null 2>&1";
    if (std::system(command.c_str()) != 0 || !fs::exists(png)) {
        Log::instance().line("note: gnuplot failed on " + script.string() + "; " + png.string() + " not drawn");
        return false;
    }
    return true;
}

} // namespace bdem::caseio
