// The suite's report: table.csv, the CDF plots (gnuplot, SVG), report.md, report.html.
#include "rovar/eval/report.hpp"

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "rovar/error.hpp"
#include "rovar/experiments/suite.hpp"

namespace rovar::experiments {

namespace fs = std::filesystem;

namespace {

std::string ReadFile(const fs::path& path) {
  std::ifstream in(path);
  if (!in) throw DataError(path.string(), 0, 0, "", "cannot read the plot");
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

std::string Fixed(double v, int decimals = 3) {
  char buffer[32];
  std::snprintf(buffer, sizeof(buffer), "%.*f", decimals, v);
  return buffer;
}

// One CDF plot per (set, conditions), walking and running pooled: the plot's file stem.
struct Group {
  std::string set, conditions;
  std::string Stem() const { return "cdf_" + set + "_" + conditions; }
  std::string Title() const { return set + " environments, " + conditions + " conditions"; }
};

std::vector<Group> Groups(const SuiteResult& result) {
  std::vector<Group> groups;
  for (const Condition& c : result.conditions) {
    const bool seen = std::any_of(groups.begin(), groups.end(), [&](const Group& g) {
      return g.set == c.set && g.conditions == c.conditions;
    });
    if (!seen) groups.push_back({c.set, c.conditions});
  }
  return groups;
}

std::vector<double> GroupErrors(const SuiteResult& result,
                                const Group& group,
                                const std::string& method) {
  std::vector<double> errors;
  for (const Condition& c : result.conditions) {
    if (c.set != group.set || c.conditions != group.conditions) continue;
    const auto it = result.stats.find(c.Name());
    if (it == result.stats.end() || it->second.count(method) == 0) continue;
    const std::vector<double>& e = it->second.at(method).errors;
    errors.insert(errors.end(), e.begin(), e.end());
  }
  std::sort(errors.begin(), errors.end());
  return errors;
}

// Writes the data files and the gnuplot script of one group; returns the script's name.
std::string WritePlot(const SuiteResult& result, const Group& group, const fs::path& dir) {
  std::ostringstream script;
  script << "set terminal svg size 640,400 dynamic font 'sans,11'\n"
         << "set output '" << group.Stem() << ".svg'\n"
         << "set title '" << group.Title() << "'\n"
         << "set xlabel 'position error (m)'\nset ylabel 'CDF'\n"
         << "set xrange [0:1]\nset yrange [0:1]\nset grid\nset key right bottom\n"
         << "plot ";
  bool first = true;
  for (const std::string& method : result.methods) {
    const std::vector<double> errors = GroupErrors(result, group, method);
    if (errors.empty()) continue;
    const std::string data = group.Stem() + "_" + method + ".dat";
    std::ostringstream rows;
    const size_t step = std::max<size_t>(1, errors.size() / 400);
    for (size_t i = 0; i < errors.size(); i += step) {
      rows << Fixed(errors[i], 4) << " "
           << Fixed(static_cast<double>(i + 1) / static_cast<double>(errors.size()), 4) << "\n";
    }
    rows << Fixed(errors.back(), 4) << " 1.0000\n";
    eval::WriteTextFile((dir / data).string(), rows.str());
    script << (first ? "" : ", \\\n     ") << "'" << data << "' with lines lw 2 title '" << method
           << "'";
    first = false;
  }
  script << "\n";
  const std::string name = group.Stem() + ".gp";
  eval::WriteTextFile((dir / name).string(), script.str());
  return name;
}

}  // namespace

void WriteReport(const SuiteResult& result, const SuiteOptions& options) {
  const fs::path dir(options.out_dir);
  fs::create_directories(dir);

  // table.csv and the markdown / HTML tables.
  std::ostringstream csv, md, html_table;
  csv << "condition,tracker,n,median_m,p90_m\n";
  md << "| condition |";
  html_table << "<table>\n<tr><th>condition</th>";
  for (const std::string& m : result.methods) {
    md << " " << m << " |";
    html_table << "<th>" << m << "</th>";
  }
  md << "\n| --- |";
  for (size_t i = 0; i < result.methods.size(); ++i) md << " --- |";
  md << "\n";
  html_table << "</tr>\n";
  for (const Condition& c : result.conditions) {
    const auto it = result.stats.find(c.Name());
    if (it == result.stats.end()) continue;
    md << "| " << c.Name() << " |";
    html_table << "<tr><td>" << c.Name() << "</td>";
    // The best median of the row in bold.
    double best = 1e9;
    for (const auto& [m, s] : it->second) {
      if (!s.errors.empty()) best = std::min(best, s.median);
    }
    for (const std::string& m : result.methods) {
      const auto s = it->second.find(m);
      if (s == it->second.end() || s->second.errors.empty()) {
        md << " - |";
        html_table << "<td>-</td>";
        continue;
      }
      const std::string cell = Fixed(s->second.median) + " / " + Fixed(s->second.p90);
      const bool is_best = s->second.median == best;
      md << " " << (is_best ? "**" + cell + "**" : cell) << " |";
      html_table << "<td>" << (is_best ? "<b>" + cell + "</b>" : cell) << "</td>";
      csv << c.Name() << "," << m << "," << s->second.errors.size() << ","
          << Fixed(s->second.median, 6) << "," << Fixed(s->second.p90, 6) << "\n";
    }
    md << "\n";
    html_table << "</tr>\n";
  }
  html_table << "</table>\n";
  eval::WriteTextFile((dir / "table.csv").string(), csv.str());

  // The CDF plots.
  std::vector<Group> groups = Groups(result);
  for (const Group& g : groups) {
    const std::string script = WritePlot(result, g, dir);
    const std::string command =
        "cd '" + dir.string() + "' && '" + options.gnuplot + "' '" + script + "' 2>&1";
    const int status = std::system(command.c_str());
    if (status != 0) {
      throw DataError((dir / script).string(), 0, 0, "",
                      "gnuplot failed (exit status " + std::to_string(status) +
                          "); is it installed (scripts/bootstrap.sh installs gnuplot-nox)?");
    }
  }

  const std::string recordings_line = [&] {
    size_t n = 0;
    for (const auto& [c, names] : result.recordings) n += names.size();
    return std::to_string(n) + " simulated recordings (" +
           std::string(options.quick ? "1 of 1 lap" : "3 of 2 laps") +
           " per condition, seeds from " + std::to_string(options.seed) + "), " +
           std::to_string(result.methods.size()) + " trackers, " + Fixed(result.seconds, 0) + " s";
  }();
  std::ostringstream report;
  report << "# rovar experiment: the paper's evaluation\n\n"
         << "`rovar experiment --suite paper" << (options.quick ? " --quick" : "") << " --out "
         << options.out_dir << "`: " << recordings_line << ".\n\n"
         << "## Median / p90 ATE (m) per condition\n\n"
         << "Errors pooled over every pose of the condition's recordings, no alignment; the "
            "best median in bold. rovar-graph runs in batch mode, rovar online.\n\n"
         << md.str() << "\n## Error CDFs (the paper's Figs. 9 and 10)\n\n";
  for (const Group& g : groups) report << "![" << g.Title() << "](" << g.Stem() << ".svg)\n\n";
  report << "Trajectories (TUM, one per tracker and agent): `tracks/RECORDING/TRACKER/`.\n";
  eval::WriteTextFile((dir / "report.md").string(), report.str());

  std::ostringstream html;
  html << "<!DOCTYPE html>\n<html><head><meta charset=\"utf-8\"><title>rovar experiment</title>\n"
       << "<style>body{font-family:sans-serif;max-width:1000px;margin:auto}"
       << "table{border-collapse:collapse}td,th{border:1px solid #ccc;padding:3px 8px;"
       << "text-align:right}</style></head><body>\n"
       << "<h1>rovar experiment: the paper's evaluation</h1>\n<p><code>rovar experiment --suite "
       << "paper" << (options.quick ? " --quick" : "") << "</code>: " << recordings_line
       << ".</p>\n<h2>Median / p90 ATE (m) per condition</h2>\n"
       << "<p>Errors pooled over every pose of the condition's recordings, no alignment; the "
          "best median in bold. rovar-graph runs in batch mode, rovar online.</p>\n"
       << html_table.str() << "<h2>Error CDFs (the paper's Figs. 9 and 10)</h2>\n";
  for (const Group& g : groups) {
    std::string svg = ReadFile(dir / (g.Stem() + ".svg"));
    const size_t open = svg.find("<svg");
    if (open != std::string::npos) svg = svg.substr(open);
    html << "<div>" << svg << "</div>\n";
  }
  html << "</body></html>\n";
  eval::WriteTextFile((dir / "report.html").string(), html.str());
}

}  // namespace rovar::experiments
