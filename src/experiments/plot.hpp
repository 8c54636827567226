#pragma once
// gnuplot for the suite's report (internal to src/experiments): every figure is a
// gnuplot script and its data files in the report folder, run there, writing STEM.svg.

#include <filesystem>
#include <string>
#include <utility>
#include <vector>

namespace rovar::experiments {

// "%.*f".
std::string Fixed(double v, int decimals = 3);

// The opening lines of a script writing STEM.svg: size, title, axis labels, grid.
std::string SvgScript(const std::string& stem,
                      const std::string& title,
                      const std::string& xlabel,
                      const std::string& ylabel,
                      int width = 640,
                      int height = 400);

// Writes DIR/STEM.gp, runs `gnuplot` on it in DIR and returns the SVG it wrote (from
// its "<svg" on, for inlining). Throws DataError naming the script when gnuplot fails
// or wrote nothing.
std::string RunGnuplot(const std::string& gnuplot,
                       const std::filesystem::path& dir,
                       const std::string& stem,
                       const std::string& script);

// The rows of a sorted sample's empirical CDF, thinned to about 400 points: "x F".
std::string CdfRows(const std::vector<double>& sorted);

// One CDF plot, a line per (name, sorted samples) series (empty ones left out; each
// written as DIR/STEM_NAME.dat), x from 0 to xmax. Returns the SVG, or "" when every
// series is empty (no plot).
std::string CdfPlot(const std::string& gnuplot,
                    const std::filesystem::path& dir,
                    const std::string& stem,
                    const std::string& title,
                    const std::string& xlabel,
                    double xmax,
                    const std::vector<std::pair<std::string, std::vector<double>>>& series,
                    int width = 640,
                    int height = 400);

}  // namespace rovar::experiments
