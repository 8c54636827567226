#include "plot.hpp"

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <sstream>

#include "rovar/error.hpp"
#include "rovar/eval/report.hpp"

namespace rovar::experiments {

namespace fs = std::filesystem;

std::string Fixed(double v, int decimals) {
  char buffer[48];
  std::snprintf(buffer, sizeof(buffer), "%.*f", decimals, v);
  return buffer;
}

std::string SvgScript(const std::string& stem,
                      const std::string& title,
                      const std::string& xlabel,
                      const std::string& ylabel,
                      int width,
                      int height) {
  std::ostringstream s;
  s << "set terminal svg size " << width << "," << height << " dynamic noenhanced font 'sans,11'\n"
    << "set output '" << stem << ".svg'\n"
    << "set title '" << title << "'\n"
    << "set xlabel '" << xlabel << "'\nset ylabel '" << ylabel << "'\nset grid\n";
  return s.str();
}

std::string RunGnuplot(const std::string& gnuplot,
                       const fs::path& dir,
                       const std::string& stem,
                       const std::string& script) {
  const std::string name = stem + ".gp";
  eval::WriteTextFile((dir / name).string(), script);
  fs::remove(dir / (stem + ".svg"));
  const std::string command = "cd '" + dir.string() + "' && '" + gnuplot + "' '" + name + "' 2>&1";
  const int status = std::system(command.c_str());
  if (status != 0) {
    throw DataError((dir / name).string(), 0, 0, "",
                    "gnuplot failed (exit status " + std::to_string(status) +
                        "); is it installed (scripts/bootstrap.sh installs gnuplot-nox)?");
  }
  std::ifstream in(dir / (stem + ".svg"));
  std::stringstream svg;
  svg << in.rdbuf();
  const std::string text = svg.str();
  const size_t open = text.find("<svg");
  if (!in || open == std::string::npos) {
    throw DataError((dir / name).string(), 0, 0, "", "gnuplot wrote no " + stem + ".svg");
  }
  return text.substr(open);
}

std::string CdfRows(const std::vector<double>& sorted) {
  std::ostringstream rows;
  if (sorted.empty()) return "";
  const size_t step = std::max<size_t>(1, sorted.size() / 400);
  for (size_t i = 0; i < sorted.size(); i += step) {
    rows << Fixed(sorted[i], 4) << " "
         << Fixed(static_cast<double>(i + 1) / static_cast<double>(sorted.size()), 4) << "\n";
  }
  rows << Fixed(sorted.back(), 4) << " 1.0000\n";
  return rows.str();
}

std::string CdfPlot(const std::string& gnuplot,
                    const fs::path& dir,
                    const std::string& stem,
                    const std::string& title,
                    const std::string& xlabel,
                    double xmax,
                    const std::vector<std::pair<std::string, std::vector<double>>>& series,
                    int width,
                    int height) {
  std::ostringstream script;
  script << SvgScript(stem, title, xlabel, "CDF", width, height)
         << "set xrange [0:" << Fixed(xmax, 2)
         << "]\nset yrange [0:1]\nset key right bottom\nplot ";
  bool first = true;
  for (const auto& [name, sorted] : series) {
    if (sorted.empty()) continue;
    const std::string data = stem + "_" + name + ".dat";
    eval::WriteTextFile((dir / data).string(), CdfRows(sorted));
    script << (first ? "" : ", \\\n     ") << "'" << data << "' with lines lw 2 title '" << name
           << "'";
    first = false;
  }
  if (first) return "";
  script << "\n";
  return RunGnuplot(gnuplot, dir, stem, script.str());
}

}  // namespace rovar::experiments
