// The suite's report: table.csv, the plots (gnuplot, SVG), report.md and report.html,
// written section by section into both documents at once (Doc).
#include "rovar/eval/report.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <deque>
#include <filesystem>
#include <map>
#include <sstream>

#include "plot.hpp"
#include "rovar/error.hpp"
#include "rovar/experiments/suite.hpp"

namespace rovar::experiments {

namespace fs = std::filesystem;

namespace {

// report.md and report.html side by side. Text is markdown-light: `code` and **bold**.
class Doc {
 public:
  void Heading(const std::string& text) {
    md_ << "\n## " << text << "\n\n";
    html_ << "<h2>" << Html(text) << "</h2>\n";
  }
  void Paragraph(const std::string& text) {
    md_ << text << "\n\n";
    html_ << "<p>" << Html(text) << "</p>\n";
  }
  void Table(const std::vector<std::string>& header,
             const std::vector<std::vector<std::string>>& rows) {
    md_ << "|";
    html_ << "<table>\n<tr>";
    for (const std::string& h : header) {
      md_ << " " << h << " |";
      html_ << "<th>" << Html(h) << "</th>";
    }
    md_ << "\n|";
    for (size_t i = 0; i < header.size(); ++i) md_ << " --- |";
    md_ << "\n";
    html_ << "</tr>\n";
    for (const std::vector<std::string>& row : rows) {
      md_ << "|";
      html_ << "<tr>";
      for (const std::string& cell : row) {
        md_ << " " << cell << " |";
        html_ << "<td>" << Html(cell) << "</td>";
      }
      md_ << "\n";
      html_ << "</tr>\n";
    }
    md_ << "\n";
    html_ << "</table>\n";
  }
  void Figure(const std::string& stem, const std::string& title, const std::string& svg) {
    md_ << "![" << title << "](" << stem << ".svg)\n\n";
    html_ << "<div>" << svg << "</div>\n";
  }
  std::string Markdown() const { return md_.str(); }
  std::string HtmlBody() const { return html_.str(); }

 private:
  // Escapes, then `x` -> <code>x</code> and **x** -> <b>x</b>.
  static std::string Html(const std::string& text) {
    std::string out;
    bool code = false, bold = false;
    for (size_t i = 0; i < text.size(); ++i) {
      const char c = text[i];
      if (c == '`') {
        out += code ? "</code>" : "<code>";
        code = !code;
      } else if (c == '*' && i + 1 < text.size() && text[i + 1] == '*') {
        out += bold ? "</b>" : "<b>";
        bold = !bold;
        ++i;
      } else if (c == '<') {
        out += "&lt;";
      } else if (c == '>') {
        out += "&gt;";
      } else if (c == '&') {
        out += "&amp;";
      } else {
        out += c;
      }
    }
    return out;
  }
  std::ostringstream md_, html_;
};

std::string Cell(const TrackerStats& s) {
  return s.errors.empty() ? "-" : Fixed(s.median) + " / " + Fixed(s.p90);
}

// Quotes a label for a gnuplot data file with tab-separated columns.
std::string Label(const std::string& text) { return "\"" + text + "\""; }

// ---- Figs. 9 and 10: the table and the CDFs ---------------------------------------------

// One CDF plot per (set, conditions), walking and running pooled.
struct Group {
  std::string set, conditions;
  std::string Stem() const { return "cdf_" + set + "_" + conditions; }
  std::string Title() const { return set + " environments, " + conditions + " conditions"; }
};

void MainSection(const SuiteResult& result,
                 const SuiteOptions& options,
                 const fs::path& dir,
                 Doc* doc) {
  std::ostringstream csv;
  csv << "condition,tracker,n,median_m,p90_m\n";
  std::vector<std::string> header = {"condition"};
  header.insert(header.end(), result.methods.begin(), result.methods.end());
  std::vector<std::vector<std::string>> rows;
  for (const Condition& c : result.conditions) {
    const auto it = result.stats.find(c.Name());
    if (it == result.stats.end()) continue;
    double best = 1e9;
    for (const auto& [m, s] : it->second) {
      if (!s.errors.empty()) best = std::min(best, s.median);
    }
    std::vector<std::string> row = {c.Name()};
    for (const std::string& m : result.methods) {
      const auto s = it->second.find(m);
      if (s == it->second.end() || s->second.errors.empty()) {
        row.push_back("-");
        continue;
      }
      row.push_back(s->second.median == best ? "**" + Cell(s->second) + "**" : Cell(s->second));
      csv << c.Name() << "," << m << "," << s->second.errors.size() << ","
          << Fixed(s->second.median, 6) << "," << Fixed(s->second.p90, 6) << "\n";
    }
    rows.push_back(row);
  }
  eval::WriteTextFile((dir / "table.csv").string(), csv.str());
  doc->Heading("Median / p90 ATE (m) per condition");
  doc->Paragraph(
      "Errors pooled over every pose of the condition's recordings, no alignment; the best "
      "median in bold. rovar-graph runs in batch mode, rovar online. The same numbers: "
      "`table.csv`.");
  doc->Table(header, rows);

  doc->Heading("Error CDFs (the paper's Figs. 9 and 10)");
  std::vector<Group> groups;
  for (const Condition& c : result.conditions) {
    const bool seen = std::any_of(groups.begin(), groups.end(), [&](const Group& g) {
      return g.set == c.set && g.conditions == c.conditions;
    });
    if (!seen) groups.push_back({c.set, c.conditions});
  }
  for (const Group& g : groups) {
    std::vector<std::pair<std::string, std::vector<double>>> series;
    for (const std::string& method : result.methods) {
      std::vector<double> errors;
      for (const Condition& c : result.conditions) {
        if (c.set != g.set || c.conditions != g.conditions) continue;
        const auto it = result.stats.find(c.Name());
        if (it == result.stats.end() || it->second.count(method) == 0) continue;
        const std::vector<double>& e = it->second.at(method).errors;
        errors.insert(errors.end(), e.begin(), e.end());
      }
      std::sort(errors.begin(), errors.end());
      series.emplace_back(method, std::move(errors));
    }
    const std::string svg =
        CdfPlot(options.gnuplot, dir, g.Stem(), g.Title(), "position error (m)", 1.0, series);
    if (!svg.empty()) doc->Figure(g.Stem(), g.Title(), svg);
  }
}

// ---- Fig. 11: trajectories ----------------------------------------------------------------

void TrajectorySection(const SuiteResult& result,
                       const SuiteOptions& options,
                       const fs::path& dir,
                       Doc* doc) {
  if (result.trajectories.empty()) return;
  doc->Heading("Trajectories against the GT (the paper's Fig. 11)");
  doc->Paragraph(
      "The first agent of the first practical run of each set, (x, y) in metres; the "
      "plot's range is the GT's. Every track is also TUM under `tracks/`.");
  int k = 0;
  for (const TrajectoryFigure& f : result.trajectories) {
    const std::string stem = "trajectory_" + std::to_string(k++);
    Eigen::Vector2d lo = Eigen::Vector2d::Constant(1e9), hi = -lo;
    std::ostringstream gt;
    for (const Eigen::Vector2d& p : f.gt) {
      lo = lo.cwiseMin(p);
      hi = hi.cwiseMax(p);
      gt << Fixed(p.x()) << " " << Fixed(p.y()) << "\n";
    }
    if (f.gt.empty()) continue;
    eval::WriteTextFile((dir / (stem + "_gt.dat")).string(), gt.str());
    std::ostringstream script;
    script << SvgScript(stem, f.title, "x (m)", "y (m)", 760, 520) << "set size ratio -1\n"
           << "set xrange [" << Fixed(lo.x() - 1.5) << ":" << Fixed(hi.x() + 1.5) << "]\n"
           << "set yrange [" << Fixed(lo.y() - 1.5) << ":" << Fixed(hi.y() + 1.5) << "]\n"
           << "set key outside right\nplot '" << stem << "_gt.dat' with lines lw 3 lc "
           << "rgb '#aaaaaa' title 'GT'";
    for (const std::string& method : result.methods) {
      const auto it = f.tracks.find(method);
      if (it == f.tracks.end()) continue;
      std::ostringstream rows;
      for (const Eigen::Vector2d& p : it->second)
        rows << Fixed(p.x()) << " " << Fixed(p.y()) << "\n";
      const std::string data = stem + "_" + method + ".dat";
      eval::WriteTextFile((dir / data).string(), rows.str());
      script << ", \\\n     '" << data << "' with lines lw 1 title '" << method << "'";
    }
    script << "\n";
    doc->Figure(stem, f.title, RunGnuplot(options.gnuplot, dir, stem, script.str()));
  }
}

// ---- Fig. 13: multi-agent -----------------------------------------------------------------

void MultiAgentSection(const SuiteResult& result,
                       const SuiteOptions& options,
                       const fs::path& dir,
                       Doc* doc) {
  if (result.multi_agent.empty()) return;
  doc->Heading("Multi-agent relative errors (the paper's Fig. 13)");
  std::string recordings;
  for (const MultiAgentResult& m : result.multi_agent) {
    for (const std::string& r : m.recordings) recordings += (recordings.empty() ? "" : ", ") + r;
  }
  doc->Paragraph(
      "Agents walking the same path in turns, practical conditions, UWB ranges between the "
      "tags (" +
      recordings +
      "). Per pair of agents and epoch: the error of their distance (m) and of the bearing "
      "from one to the other (degrees), median / p90. The paper: 30-35 cm and 2.5-3 degrees.");
  std::vector<std::string> header = {"tracker"};
  for (const MultiAgentResult& m : result.multi_agent) {
    header.push_back(std::to_string(m.agents) + " agents: distance (m)");
    header.push_back(std::to_string(m.agents) + " agents: angle (deg)");
  }
  std::vector<std::vector<std::string>> rows;
  for (const std::string& method : result.methods) {
    std::vector<std::string> row = {method};
    for (const MultiAgentResult& m : result.multi_agent) {
      for (const auto* errors : {&m.distance_m, &m.angle_deg}) {
        const auto it = errors->find(method);
        row.push_back(it == errors->end() || it->second.empty()
                          ? "-"
                          : Fixed(eval::Percentile(it->second, 50)) + " / " +
                                Fixed(eval::Percentile(it->second, 90)));
      }
    }
    rows.push_back(row);
  }
  doc->Table(header, rows);
  for (const MultiAgentResult& m : result.multi_agent) {
    for (const bool distance : {true, false}) {
      const std::string what = distance ? "distance" : "angle";
      const std::string stem = "multi_" + std::to_string(m.agents) + "_" + what;
      const std::string title = std::to_string(m.agents) + " agents: relative " + what + " error";
      const auto& errors = distance ? m.distance_m : m.angle_deg;
      std::vector<std::pair<std::string, std::vector<double>>> series;
      for (const std::string& method : result.methods) {
        const auto it = errors.find(method);
        if (it != errors.end()) series.emplace_back(method, it->second);
      }
      const std::string svg =
          CdfPlot(options.gnuplot, dir, stem, title, distance ? "error (m)" : "error (degrees)",
                  distance ? 1.0 : 20.0, series, 480, 320);
      if (!svg.empty()) doc->Figure(stem, title, svg);
    }
  }
}

// ---- Fig. 8: attention ---------------------------------------------------------------------

void AttentionSection(const SuiteResult& result,
                      const SuiteOptions& options,
                      const fs::path& dir,
                      Doc* doc) {
  if (!result.attention || result.attention->points.empty()) return;
  const AttentionFigure& f = *result.attention;
  doc->Heading("FusionNet's attention over time (the paper's Fig. 8)");
  doc->Paragraph("`" + f.recording +
                 "`: the corridor, its dim east end (VO weak, shaded grey), the concrete "
                 "storage room where every anchor is NLoS (RF weak, shaded red), then the open "
                 "plan. a_rf and a_vo are the means of the masks on the RF and VO features; q "
                 "is the reliability each is trained to predict, from the GT (dataset.hpp).");
  const std::string agent = f.points.front().agent;
  const double t0 = f.points.front().t_ns * 1e-9;
  std::ostringstream rows, spans;
  std::deque<std::array<double, 3>> window;  // t, a_rf, a_vo
  // Shaded spans: runs of dim or RF-weak nodes.
  int span_kind = -1;
  double span_start = 0.0, last_t = 0.0;
  const auto close_span = [&](double t_end) {
    if (span_kind < 0) return;
    spans << "set object rect from " << Fixed(span_start, 2) << ", graph 0 to " << Fixed(t_end, 2)
          << ", graph 1 fc rgb '" << (span_kind == 0 ? "#999999" : "#e06060")
          << "' fs transparent solid 0.25 noborder behind\n";
    span_kind = -1;
  };
  for (const AttentionPoint& p : f.points) {
    if (p.agent != agent) continue;
    const AttentionSegment segment = SegmentOf(p);
    const double t = p.t_ns * 1e-9 - t0;
    // The plot: the mean over the last second (a node without a fix has a_rf near 0,
    // which would draw a comb in the bright parts).
    window.push_back({t, p.a_rf, p.a_vo});
    while (window.front()[0] < t - 1.0) window.pop_front();
    double rf = 0.0, vo = 0.0;
    for (const auto& w : window) {
      rf += w[1];
      vo += w[2];
    }
    rows << Fixed(t, 2) << " " << Fixed(rf / window.size()) << " " << Fixed(vo / window.size())
         << "\n";
    const int kind = segment == AttentionSegment::kDim         ? 0
                     : segment == AttentionSegment::kHeavyNlos ? 1
                                                               : -1;
    if (kind != span_kind) {
      close_span(t);
      if (kind >= 0) {
        span_kind = kind;
        span_start = t;
      }
    }
    last_t = t;
  }
  close_span(last_t);
  std::vector<std::vector<std::string>> table;
  for (const AttentionSegmentMean& m : MeansBySegment(f.points)) {
    if (m.nodes == 0) continue;
    const bool gt = m.with_gt > 0;
    table.push_back({SegmentName(m.segment), std::to_string(m.nodes), Fixed(m.a_rf), Fixed(m.a_vo),
                     gt ? Fixed(m.q_rf) : "-", gt ? Fixed(m.q_vo) : "-"});
  }
  doc->Table({"segment", "nodes", "a_rf", "a_vo", "q_rf", "q_vo"}, table);
  const std::string stem = "attention";
  eval::WriteTextFile((dir / "attention.dat").string(), rows.str());
  std::ostringstream script;
  script << SvgScript(stem, "attention of " + agent + ", 1 s means (grey: dim, red: NLoS >= 80 %)",
                      "time (s)", "attention weight", 900, 320)
         << "set yrange [0:1.05]\nset key outside right\n"
         << spans.str() << "plot 'attention.dat' using 1:2 with lines lw 2 title 'a_rf', "
         << "'' using 1:3 with lines lw 2 title 'a_vo'\n";
  doc->Figure(stem, "attention over time", RunGnuplot(options.gnuplot, dir, stem, script.str()));
}

// ---- Figs. 14 and 15: ablations and training size -----------------------------------------

void LearnedSection(const SuiteResult& result,
                    const SuiteOptions& options,
                    const fs::path& dir,
                    Doc* doc) {
  if (!result.ablations.empty()) {
    doc->Heading("Ablations (the paper's Fig. 14)");
    doc->Paragraph(
        "Median / p90 ATE (m) over every recording of the table above, by set. `shipped`: "
        "the default tracker and models; the variants change one thing (a setting, or a "
        "model trained the shipped way with one part removed).");
    std::vector<std::vector<std::string>> rows;
    std::ostringstream bars;
    for (const VariantResult& v : result.ablations) {
      rows.push_back({v.tracker, v.name, Cell(v.trained), Cell(v.unseen)});
      bars << Label(v.tracker + ": " + v.name) << "\t" << Fixed(v.trained.median) << "\t"
           << Fixed(v.unseen.median) << "\n";
    }
    doc->Table({"tracker", "variant", "trained", "unseen"}, rows);
    eval::WriteTextFile((dir / "ablations.dat").string(), bars.str());
    std::ostringstream script;
    script << SvgScript("ablations", "ablations: median ATE", "", "median ATE (m)", 900, 420)
           << "set datafile separator '\\t'\nset style data histograms\n"
           << "set style histogram clustered gap 1\nset style fill solid 0.8 border -1\n"
           << "set boxwidth 0.9\nset xtics rotate by 30 right font ',9'\nset bmargin 10\n"
           << "set yrange [0:*]\nplot 'ablations.dat' using 2:xtic(1) title 'trained', '' using 3 "
              "title 'unseen'\n";
    doc->Figure("ablations", "ablations",
                RunGnuplot(options.gnuplot, dir, "ablations", script.str()));
  }
  if (!result.training_size.empty()) {
    doc->Heading("Training-data size (the paper's Fig. 15)");
    doc->Paragraph(
        "Models trained on a share of the training recordings (the split's shuffled "
        "order; validation and test unchanged); 100 % is the shipped model. Median / p90 "
        "ATE (m) over the recordings of the table above.");
    std::vector<std::vector<std::string>> rows;
    std::map<std::string, std::vector<const VariantResult*>> by_tracker;
    for (const VariantResult& v : result.training_size) by_tracker[v.tracker].push_back(&v);
    std::ostringstream script;
    script << SvgScript("training_size", "median ATE vs training data", "training recordings (%)",
                        "median ATE (m)", 640, 400)
           << "set logscale y\nset key outside right\nset xrange [0:105]\nplot ";
    bool first = true;
    for (auto& [tracker, points] : by_tracker) {
      std::sort(points.begin(), points.end(), [](const VariantResult* a, const VariantResult* b) {
        return a->fraction < b->fraction;
      });
      std::ostringstream data;
      for (const VariantResult* v : points) {
        rows.push_back(
            {tracker, Fixed(100.0 * v->fraction, 0) + " %", Cell(v->trained), Cell(v->unseen)});
        data << Fixed(100.0 * v->fraction, 0) << " " << Fixed(v->trained.median, 4) << " "
             << Fixed(v->unseen.median, 4) << "\n";
      }
      const std::string file = "training_size_" + tracker + ".dat";
      eval::WriteTextFile((dir / file).string(), data.str());
      script << (first ? "" : ", \\\n     ") << "'" << file
             << "' using 1:2 with linespoints lw 2 title '" << tracker << " trained', '" << file
             << "' using 1:3 with linespoints lw 2 dt 2 title '" << tracker << " unseen'";
      first = false;
    }
    script << "\n";
    doc->Table({"tracker", "training recordings", "trained", "unseen"}, rows);
    doc->Figure("training_size", "training size",
                RunGnuplot(options.gnuplot, dir, "training_size", script.str()));
  }
}

// ---- Table 3 and Fig. 12: latency ----------------------------------------------------------

void LatencySection(const SuiteResult& result,
                    const SuiteOptions& options,
                    const fs::path& dir,
                    Doc* doc) {
  const LatencyResult& l = result.latency;
  if (l.rows.empty() && l.frontend.empty()) return;
  doc->Heading("Latency, model size, parameters (the paper's Table 3, Fig. 12)");
  doc->Paragraph(
      "Wall clock on this machine, one core (OpenCV on one thread), while the suite runs: "
      "per epoch on `" +
      l.recording +
      "`. The paper's desktop: fusion 2.61 ms per epoch, BB 126.91 ms, model 5.05 MB vs 341 "
      "MB; VO 43.67 ms per frame at 900 features. `build/bench/bench_learned`, `bench_rf` and "
      "`bench_vo` measure the same on a quiet machine.");
  std::vector<std::vector<std::string>> rows;
  for (const LatencyRow& r : l.rows) {
    rows.push_back({r.name, std::to_string(r.samples), Fixed(r.median_ms, 3),
                    std::isnan(r.p99_ms) ? "-" : Fixed(r.p99_ms, 3),
                    r.model.empty() ? "-" : r.model,
                    r.parameters > 0 ? std::to_string(r.parameters) : "-"});
  }
  doc->Table({"", "epochs", "median (ms)", "p99 (ms)", "model", "parameters"}, rows);
  if (l.frontend.empty()) return;
  std::vector<std::vector<std::string>> fe;
  std::ostringstream data;
  for (const FrontEndPoint& p : l.frontend) {
    fe.push_back({std::to_string(p.budget), Fixed(p.median_ms, 2), Fixed(p.p99_ms, 2),
                  Fixed(p.keypoints, 0), Fixed(100.0 * p.tracked, 0) + " %"});
    data << p.budget << " " << Fixed(p.median_ms, 3) << " " << Fixed(p.p99_ms, 3) << " "
         << Fixed(p.keypoints, 1) << "\n";
  }
  doc->Paragraph(
      "The ORB stereo front end on frames rendered along office-1's corridor (favourable "
      "light), per frame, against the ORB feature budget; M: the matched keypoints.");
  doc->Table({"ORB features", "median (ms)", "p99 (ms)", "M", "tracked"}, fe);
  eval::WriteTextFile((dir / "frontend.dat").string(), data.str());
  std::ostringstream script;
  script << SvgScript("frontend", "VO front end per frame vs ORB budget", "ORB features",
                      "time per frame (ms)", 640, 360)
         << "set y2label 'M (matched keypoints)'\nset y2tics\nset ytics nomirror\n"
         << "set yrange [0:*]\nset y2range [0:*]\nset key left top\n"
         << "plot 'frontend.dat' using 1:2 with linespoints lw 2 title 'median', '' using 1:3 "
            "with linespoints lw 2 dt 2 title 'p99', '' using 1:4 axes x1y2 with linespoints lw "
            "2 title 'M'\n";
  doc->Figure("frontend", "front end vs ORB budget",
              RunGnuplot(options.gnuplot, dir, "frontend", script.str()));
}

// ---- the real-data section -----------------------------------------------------------

void RealDataSection(const SuiteResult& result, Doc* doc) {
  const RealDataResult& real = result.real_data;
  if (real.rows.empty() && real.nlos.empty() && real.notes.empty()) return;
  doc->Heading("Real data");
  doc->Paragraph(
      "The public datasets under the data folder with UWB ranges and GT, imported by `rovar "
      "import` (its documented conversions), through rf, rovar-graph (batch) and, where the "
      "recording has odometry (libRSF's wheels, NTU VIRAL's SLAM), ekf, all with their "
      "defaults. Each dataset's own estimates on the same GT, marked (dataset): the "
      "cucudasluv authors' LS and ESKF, the ISAS UWB device's fix. Median / p90 ATE (m), "
      "planar, no alignment; 0 poses: the "
      "tracker gave no estimate (RCV sequences 2 and 5 have their four anchors on one line, "
      "which leaves a planar fix ambiguous: rf refuses it; the RF module's 3-D fix is in "
      "`rovar rf-report`).");
  std::vector<std::vector<std::string>> rows;
  for (const RealDataRow& r : real.rows) {
    rows.push_back({r.dataset, r.run.empty() ? "-" : r.run, r.tracker,
                    std::to_string(r.stats.errors.size()), Cell(r.stats)});
  }
  doc->Table({"dataset", "run", "tracker", "poses", "median / p90"}, rows);
  if (!real.nlos.empty()) {
    doc->Paragraph(
        "NLoS identification on the JaronFontaine DW1000 diagnostics (positive = NLoS; "
        "`rovar nlos-benchmark`): the rx - first-path rule against the classifiers, train "
        "and test tag locations disjoint. Figures in %.");
    std::vector<std::vector<std::string>> nlos;
    for (const rf::NlosBenchmarkRow& r : real.nlos) {
      const rf::NlosMetrics& m = r.metrics;
      nlos.push_back({r.split, r.model, r.feature_set, Fixed(100 * m.accuracy, 1),
                      Fixed(100 * m.f1, 1), Fixed(100 * m.precision, 1), Fixed(100 * m.recall, 1),
                      Fixed(100 * m.specificity, 1)});
    }
    doc->Table(
        {"split", "model", "features", "accuracy", "F1", "precision", "recall", "specificity"},
        nlos);
  }
  for (const std::string& note : real.notes) doc->Paragraph(note);
}

}  // namespace

void WriteReport(const SuiteResult& result, const SuiteOptions& options) {
  const fs::path dir(options.out_dir);
  fs::create_directories(dir);
  size_t n = 0;
  for (const auto& [c, names] : result.recordings) n += names.size();
  const std::string command = "rovar experiment --suite paper" +
                              std::string(options.quick ? " --quick" : "") + " --out " +
                              options.out_dir;
  const std::string summary = std::to_string(n) + " simulated recordings (" +
                              (options.quick ? "1 of 1 lap" : "3 of 2 laps") +
                              " per condition, seeds from " + std::to_string(options.seed) + "), " +
                              std::to_string(result.methods.size()) + " trackers, " +
                              Fixed(result.seconds, 0) + " s in all.";

  Doc doc;
  doc.Paragraph("`" + command + "`: " + summary);
  MainSection(result, options, dir, &doc);
  TrajectorySection(result, options, dir, &doc);
  MultiAgentSection(result, options, dir, &doc);
  AttentionSection(result, options, dir, &doc);
  LearnedSection(result, options, dir, &doc);
  LatencySection(result, options, dir, &doc);
  RealDataSection(result, &doc);
  if (!result.notes.empty()) {
    doc.Heading("Notes");
    for (const std::string& note : result.notes) doc.Paragraph(note);
  }

  eval::WriteTextFile((dir / "report.md").string(),
                      "# rovar experiment: the paper's evaluation\n\n" + doc.Markdown());
  std::ostringstream html;
  html << "<!DOCTYPE html>\n<html><head><meta charset=\"utf-8\"><title>rovar experiment</title>\n"
       << "<style>body{font-family:sans-serif;max-width:1100px;margin:auto}"
       << "table{border-collapse:collapse}td,th{border:1px solid #ccc;padding:3px 8px;"
       << "text-align:right}</style></head><body>\n"
       << "<h1>rovar experiment: the paper's evaluation</h1>\n"
       << doc.HtmlBody() << "</body></html>\n";
  eval::WriteTextFile((dir / "report.html").string(), html.str());
}

}  // namespace rovar::experiments
