#pragma once
// PNG line plots through gnuplot (Debian's gnuplot-nox). The script is kept beside the PNG so a user
// can restyle the plot; when gnuplot is missing the tool says so and carries on (the CSV has the data).

#include <filesystem>
#include <string>
#include <vector>

namespace bdem::caseio {

struct PlotSeries {
    explicit PlotSeries(std::string seriesTitle, std::string seriesStyle = "linespoints")
        : title(std::move(seriesTitle)), style(std::move(seriesStyle)) {}
    std::string title;
    std::string style; ///< gnuplot style: lines, points, linespoints, or "band" (between yLow and yHigh)
    std::vector<double> x, y;
    std::vector<double> yLow, yHigh;
};

struct PlotSpec {
    std::string title, xLabel, yLabel;
    bool logX = false;
    std::vector<PlotSeries> series;
};

/// Writes <png>.gp and renders <png>. Returns false (after logging why) when gnuplot is not available
/// or fails; never throws for a plotting problem.
bool plotPng(const std::filesystem::path& png, const PlotSpec& spec);

} // namespace bdem::caseio
