#include "rovar/eval/report.hpp"

#include <algorithm>
#include <cinttypes>
#include <cstdio>
#include <fstream>
#include <set>
#include <utility>

#include "rovar/error.hpp"
#include "rovar/io/output.hpp"

namespace rovar::eval {
namespace {

std::string Fixed(double value, int decimals) {
  char buffer[64];
  std::snprintf(buffer, sizeof(buffer), "%.*f", decimals, value);
  return buffer;
}

// Seconds with 9 decimals, exact from integer nanoseconds.
std::string Seconds(int64_t t_ns) {
  const bool negative = t_ns < 0;
  const uint64_t magnitude =
      negative ? static_cast<uint64_t>(-(t_ns + 1)) + 1 : static_cast<uint64_t>(t_ns);
  char buffer[64];
  std::snprintf(buffer, sizeof(buffer), "%s%" PRIu64 ".%09" PRIu64, negative ? "-" : "",
                magnitude / static_cast<uint64_t>(kNsPerSecond),
                magnitude % static_cast<uint64_t>(kNsPerSecond));
  return buffer;
}

// RFC 4180: quote a field holding a comma, quote or line break.
std::string CsvField(const std::string& text) {
  if (text.find_first_of(",\"\r\n") == std::string::npos) return text;
  std::string quoted = "\"";
  for (const char c : text) {
    if (c == '"') quoted += '"';
    quoted += c;
  }
  return quoted + "\"";
}

std::string CsvLine(const std::vector<std::string>& fields) {
  std::string line;
  for (size_t k = 0; k < fields.size(); ++k) {
    if (k > 0) line += ',';
    line += CsvField(fields[k]);
  }
  return line + "\n";
}

// Columns padded to their widest cell, two spaces apart; text columns (left_aligned)
// padded on the right, the others on the left. A dashed rule under the header.
std::string RenderTable(const std::vector<std::string>& header,
                        const std::vector<bool>& left_aligned,
                        const std::vector<std::vector<std::string>>& rows) {
  std::vector<size_t> widths(header.size());
  for (size_t c = 0; c < header.size(); ++c) widths[c] = header[c].size();
  for (const auto& row : rows) {
    for (size_t c = 0; c < row.size(); ++c) widths[c] = std::max(widths[c], row[c].size());
  }
  auto render_row = [&](const std::vector<std::string>& row) {
    std::string line;
    for (size_t c = 0; c < row.size(); ++c) {
      if (c > 0) line += "  ";
      const std::string pad(widths[c] - row[c].size(), ' ');
      line += left_aligned[c] ? row[c] + pad : pad + row[c];
    }
    while (!line.empty() && line.back() == ' ') line.pop_back();
    return line + "\n";
  };
  std::string text = render_row(header);
  std::vector<std::string> rule;
  for (const size_t width : widths) rule.emplace_back(width, '-');
  text += render_row(rule);
  for (const auto& row : rows) text += render_row(row);
  return text;
}

// The ATE rows of every tracker: per agent, then the pooled row.
std::vector<std::pair<std::string, const AteResult*>> AteRows(
    const std::vector<TrackerEvaluation>& evaluations) {
  std::vector<std::pair<std::string, const AteResult*>> rows;
  for (const TrackerEvaluation& evaluation : evaluations) {
    for (const AteResult& result : evaluation.per_agent) {
      rows.emplace_back(evaluation.tracker, &result);
    }
    rows.emplace_back(evaluation.tracker, &evaluation.all);
  }
  return rows;
}

}  // namespace

std::vector<TrackerEvaluation> EvaluateTrackers(
    const std::map<std::string, Trajectories>& estimates,
    const Recording& recording,
    const AteOptions& options) {
  std::set<std::string> gt_agents;
  for (const GtSample& sample : recording.gt) gt_agents.insert(sample.agent);
  std::map<std::string, std::vector<GtSample>> gts;
  for (const std::string& agent : gt_agents) gts[agent] = GtOfAgent(recording, agent);

  std::vector<TrackerEvaluation> evaluations;
  for (const auto& [tracker, trajectories] : estimates) {
    std::set<std::string> agents = gt_agents;
    for (const auto& entry : trajectories) agents.insert(entry.first);

    TrackerEvaluation evaluation;
    evaluation.tracker = tracker;
    evaluation.all.agent = kAllAgents;
    for (const std::string& agent : agents) {
      AteResult result;
      const auto estimate = trajectories.find(agent);
      if (estimate != trajectories.end()) {
        const auto gt = gts.find(agent);
        result = ComputeAte(estimate->second,
                            gt != gts.end() ? gt->second : std::vector<GtSample>{}, options);
      }
      result.agent = agent;
      AteResult& all = evaluation.all;
      all.n_estimates += result.n_estimates;
      all.n_associated += result.n_associated;
      all.errors.insert(all.errors.end(), result.errors.begin(), result.errors.end());
      all.errors_3d.insert(all.errors_3d.end(), result.errors_3d.begin(), result.errors_3d.end());
      all.times_ns.insert(all.times_ns.end(), result.times_ns.begin(), result.times_ns.end());
      evaluation.per_agent.push_back(std::move(result));
    }
    evaluation.all.stats = ComputeStats(evaluation.all.errors);
    evaluation.all.stats_3d = ComputeStats(evaluation.all.errors_3d);
    evaluation.pairs = ComputeRelativeErrors(trajectories, recording, options);
    evaluations.push_back(std::move(evaluation));
  }
  return evaluations;
}

std::string FormatAteTable(const std::vector<TrackerEvaluation>& evaluations) {
  bool any_z = false;
  for (const auto& [tracker, result] : AteRows(evaluations)) any_z |= result->stats_3d.count > 0;
  std::vector<std::vector<std::string>> rows;
  for (const auto& [tracker, result] : AteRows(evaluations)) {
    const ErrorStats& s = result->stats;
    rows.push_back({tracker, result->agent, std::to_string(s.count), Fixed(s.median, 3),
                    Fixed(s.mean, 3), Fixed(s.rmse, 3), Fixed(s.p90, 3), Fixed(s.max, 3)});
    if (any_z) {
      rows.back().push_back(Fixed(result->stats_3d.median, 3));
      rows.back().push_back(Fixed(result->stats_3d.p90, 3));
    }
  }
  std::vector<std::string> header = {"tracker", "agent", "n",   "median",
                                     "mean",    "rmse",  "p90", "max"};
  if (any_z) header.insert(header.end(), {"median_3d", "p90_3d"});
  std::vector<bool> left(header.size(), false);
  left[0] = left[1] = true;
  return std::string(any_z ? "ATE (m; x, y, and with z where the GT has it)\n" : "ATE (m)\n") +
         RenderTable(header, left, rows);
}

std::string FormatAteCsv(const std::vector<TrackerEvaluation>& evaluations) {
  std::string csv =
      CsvLine({"tracker", "agent", "n_estimates", "n_associated", "median_m", "mean_m", "rmse_m",
               "p90_m", "max_m", "n_3d", "median_3d_m", "p90_3d_m"});
  for (const auto& [tracker, result] : AteRows(evaluations)) {
    const ErrorStats& s = result->stats;
    const ErrorStats& s3 = result->stats_3d;
    csv += CsvLine({tracker, result->agent, std::to_string(result->n_estimates),
                    std::to_string(result->n_associated), Fixed(s.median, 6), Fixed(s.mean, 6),
                    Fixed(s.rmse, 6), Fixed(s.p90, 6), Fixed(s.max, 6), std::to_string(s3.count),
                    Fixed(s3.median, 6), Fixed(s3.p90, 6)});
  }
  return csv;
}

std::string FormatPairTable(const std::vector<TrackerEvaluation>& evaluations) {
  std::vector<std::vector<std::string>> rows;
  for (const TrackerEvaluation& evaluation : evaluations) {
    for (const PairResult& pair : evaluation.pairs) {
      rows.push_back({evaluation.tracker, pair.agent_a + "-" + pair.agent_b,
                      std::to_string(pair.n_associated), Fixed(pair.distance_m.median, 3),
                      Fixed(pair.distance_m.p90, 3), Fixed(pair.angle_deg.median, 2),
                      Fixed(pair.angle_deg.p90, 2)});
    }
  }
  return "Relative errors between agents (distance m, angle deg)\n" +
         RenderTable(
             {"tracker", "pair", "n", "dist_median", "dist_p90", "angle_median", "angle_p90"},
             {true, true, false, false, false, false, false}, rows);
}

std::string FormatPairCsv(const std::vector<TrackerEvaluation>& evaluations) {
  std::string csv =
      CsvLine({"tracker", "agent_a", "agent_b", "n_epochs", "n_associated", "n_too_close",
               "dist_median_m", "dist_mean_m", "dist_p90_m", "dist_max_m", "angle_median_deg",
               "angle_mean_deg", "angle_p90_deg", "angle_max_deg"});
  for (const TrackerEvaluation& evaluation : evaluations) {
    for (const PairResult& pair : evaluation.pairs) {
      const ErrorStats& d = pair.distance_m;
      const ErrorStats& a = pair.angle_deg;
      csv += CsvLine({evaluation.tracker, pair.agent_a, pair.agent_b, std::to_string(pair.n_epochs),
                      std::to_string(pair.n_associated), std::to_string(pair.n_too_close),
                      Fixed(d.median, 6), Fixed(d.mean, 6), Fixed(d.p90, 6), Fixed(d.max, 6),
                      Fixed(a.median, 6), Fixed(a.mean, 6), Fixed(a.p90, 6), Fixed(a.max, 6)});
    }
  }
  return csv;
}

std::string FormatPoseErrorsCsv(const std::vector<TrackerEvaluation>& evaluations) {
  std::string csv = CsvLine({"tracker", "t", "agent", "error_m"});
  for (const TrackerEvaluation& evaluation : evaluations) {
    for (const AteResult& result : evaluation.per_agent) {
      for (size_t k = 0; k < result.errors.size(); ++k) {
        csv += CsvLine({evaluation.tracker, Seconds(result.times_ns[k]), result.agent,
                        Fixed(result.errors[k], 6)});
      }
    }
  }
  return csv;
}

void WriteTextFile(const std::string& path, const std::string& text) {
  io::WriteFileAtomically(path, text);
}

void WritePoseErrorsCsv(const std::vector<TrackerEvaluation>& evaluations,
                        const std::string& path) {
  WriteTextFile(path, FormatPoseErrorsCsv(evaluations));
}

}  // namespace rovar::eval
