// Summary of a recording for `rovar inspect` (definitions in include/rovar/io/inspect.hpp).

#include "rovar/io/inspect.hpp"

#include <algorithm>
#include <cstdarg>
#include <cstdio>
#include <limits>
#include <map>
#include <tuple>

#include "io/csv.hpp"

namespace rovar::io {
namespace {

using TruthKey = std::tuple<int64_t, std::string, std::string>;

std::optional<double> Median(std::vector<double> values) {
  if (values.empty()) return std::nullopt;
  return ComputeStats(std::move(values)).median;
}

__attribute__((format(printf, 1, 2))) std::string Printf(const char* format, ...) {
  char buf[1024];
  va_list args;
  va_start(args, format);
  std::vsnprintf(buf, sizeof(buf), format, args);
  va_end(args);
  return buf;
}

// Ground truth of one agent, sorted by time, for linear interpolation.
class GtTrack {
 public:
  explicit GtTrack(std::vector<const GtSample*> samples) : samples_(std::move(samples)) {
    std::stable_sort(samples_.begin(), samples_.end(),
                     [](const GtSample* a, const GtSample* b) { return a->t_ns < b->t_ns; });
  }

  bool Covers(int64_t t_ns) const {
    return !samples_.empty() && t_ns >= samples_.front()->t_ns && t_ns <= samples_.back()->t_ns;
  }

  // Interpolated x, y and (when both neighbours have it) z at t_ns; requires Covers().
  Eigen::Vector2d Xy(int64_t t_ns, std::optional<double>* z) const {
    auto it = std::lower_bound(samples_.begin(), samples_.end(), t_ns,
                               [](const GtSample* s, int64_t t) { return s->t_ns < t; });
    const GtSample* b = *it;
    const GtSample* a = it == samples_.begin() ? b : *(it - 1);
    if (b->t_ns == t_ns) a = b;
    const double w =
        a == b ? 0.0 : static_cast<double>(t_ns - a->t_ns) / static_cast<double>(b->t_ns - a->t_ns);
    *z = std::nullopt;
    if (a->z && b->z) *z = *a->z + w * (*b->z - *a->z);
    return {a->x + w * (b->x - a->x), a->y + w * (b->y - a->y)};
  }

  bool empty() const { return samples_.empty(); }

 private:
  std::vector<const GtSample*> samples_;
};

StreamStats Stream(int samples, double duration_s) {
  return {samples, duration_s > 0.0 ? samples / duration_s : 0.0};
}

// VO statistics of one agent: median keypoints and tracking-loss stretches (visual
// samples only: odometry has no keypoints and is never lost).
void SummarizeVo(const std::vector<const VoSample*>& vo,
                 const SummaryOptions& options,
                 AgentSummary* out) {
  if (vo.empty()) return;
  std::vector<double> keypoints;
  for (const VoSample* s : vo) {
    if (s->visual()) keypoints.push_back(s->keypoints);
  }
  out->median_keypoints = Median(keypoints);
  const int64_t min_ns = static_cast<int64_t>(options.loss_min_s * 1e9 + 0.5);
  bool in_run = false;
  int64_t run_start = 0, run_end = 0;
  auto close_run = [&] {
    if (in_run && run_end - run_start >= min_ns) ++out->tracking_loss_stretches;
    in_run = false;
  };
  for (const VoSample* s : vo) {
    if (s->visual() && s->keypoints < options.loss_keypoints) {
      if (!in_run) run_start = s->t_ns;
      in_run = true;
      run_end = s->t_ns;
    } else {
      close_run();
    }
  }
  close_run();
}

std::string StatsLine(const ErrorStats& stats) {
  return Printf("n=%d median %.3f mean %.3f p90 %.3f", stats.count, stats.median, stats.mean,
                stats.p90);
}

}  // namespace

bool SummaryOptions::IsValid(std::string* error) const {
  if (loss_keypoints < 0) {
    if (error) *error = "loss_keypoints must be >= 0";
    return false;
  }
  if (!(loss_min_s >= 0.0) || loss_min_s > 1e6) {
    if (error) *error = "loss_min_s must be in [0, 1e6] s";
    return false;
  }
  return true;
}

RecordingSummary Summarize(const Recording& rec, const SummaryOptions& options) {
  std::string options_error;
  if (!options.IsValid(&options_error)) throw DataError("SummaryOptions: " + options_error);
  RecordingSummary summary;
  summary.uwb_ranges = static_cast<int>(rec.uwb.size());

  // Streams grouped by agent, each sorted by time.
  std::map<std::string, std::vector<const UwbRange*>> uwb;
  std::map<std::string, std::vector<const VoSample*>> vo;
  std::map<std::string, std::vector<const GtSample*>> gt;
  std::map<std::string, std::vector<int64_t>> times;  // every stream's times
  std::map<std::string, int> imu_count, inter_count;
  for (const auto& r : rec.uwb) uwb[r.agent].push_back(&r), times[r.agent].push_back(r.t_ns);
  for (const auto& s : rec.vo) vo[s.agent].push_back(&s), times[s.agent].push_back(s.t_ns);
  for (const auto& s : rec.gt) gt[s.agent].push_back(&s), times[s.agent].push_back(s.t_ns);
  for (const auto& s : rec.imu) ++imu_count[s.agent], times[s.agent].push_back(s.t_ns);
  for (const auto& r : rec.inter_agent) ++inter_count[r.agent], times[r.agent].push_back(r.t_ns);
  for (auto& [agent, samples] : vo) {
    std::stable_sort(samples.begin(), samples.end(),
                     [](const VoSample* a, const VoSample* b) { return a->t_ns < b->t_ns; });
  }

  for (const std::string& agent : rec.Agents()) {
    AgentSummary a;
    a.agent = agent;
    const std::vector<int64_t>& t = times[agent];
    if (!t.empty()) {
      a.t_first_ns = *std::min_element(t.begin(), t.end());
      a.t_last_ns = *std::max_element(t.begin(), t.end());
    }
    a.duration_s = NsToSeconds(a.t_last_ns - a.t_first_ns);
    a.uwb = Stream(static_cast<int>(uwb[agent].size()), a.duration_s);
    std::vector<std::string> ranged;
    for (const UwbRange* r : uwb[agent]) ranged.push_back(r->anchor);
    std::sort(ranged.begin(), ranged.end());
    a.uwb_anchors = static_cast<int>(std::unique(ranged.begin(), ranged.end()) - ranged.begin());
    if (a.uwb_anchors > 0) a.uwb_epoch_rate_hz = a.uwb.rate_hz / a.uwb_anchors;
    a.vo = Stream(static_cast<int>(vo[agent].size()), a.duration_s);
    a.gt = Stream(static_cast<int>(gt[agent].size()), a.duration_s);
    a.imu = Stream(imu_count[agent], a.duration_s);
    a.inter_agent = Stream(inter_count[agent], a.duration_s);
    SummarizeVo(vo[agent], options, &a);
    summary.agents.push_back(a);
  }

  // uwb_truth, keyed by (t, agent, anchor).
  std::map<TruthKey, bool> truth;
  summary.has_truth = !rec.uwb_truth.empty();
  for (const auto& r : rec.uwb_truth) truth[{r.t_ns, r.agent, r.anchor}] = r.nlos;

  // Per-range NLoS label and range error.
  std::map<std::string, std::vector<double>> errors_by_anchor;
  std::map<std::string, std::pair<int, int>> nlos_by_anchor;  // (matched, nlos)
  std::map<std::string, int> ranges_by_anchor;
  std::vector<double> errors, errors_los, errors_nlos;
  std::map<std::string, GtTrack> tracks;
  for (auto& [agent, samples] : gt) tracks.emplace(agent, GtTrack(samples));
  int nlos_total = 0, missing_z = 0, unknown_anchor = 0;
  for (const UwbRange& r : rec.uwb) {
    ++ranges_by_anchor[r.anchor];
    std::optional<bool> nlos;
    if (auto it = truth.find({r.t_ns, r.agent, r.anchor}); it != truth.end()) {
      nlos = it->second;
      ++summary.truth_matched;
      nlos_total += *nlos;
      auto& counts = nlos_by_anchor[r.anchor];
      ++counts.first;
      counts.second += *nlos;
    }
    if (rec.gt.empty()) continue;
    auto track = tracks.find(r.agent);
    if (track == tracks.end() || !track->second.Covers(r.t_ns)) {
      ++summary.ranges_outside_gt;
      continue;
    }
    const Anchor* anchor = rec.FindAnchor(r.anchor);
    if (!anchor) {
      ++unknown_anchor;
      continue;
    }
    std::optional<double> z;
    const Eigen::Vector2d xy = track->second.Xy(r.t_ns, &z);
    if (!z) z = rec.meta.tag_height_m;
    if (!z) {
      ++missing_z;
      continue;
    }
    const double error =
        r.range_m - (Eigen::Vector3d(xy.x(), xy.y(), *z) - anchor->p_w_anchor).norm();
    errors.push_back(error);
    errors_by_anchor[r.anchor].push_back(error);
    if (nlos) (*nlos ? errors_nlos : errors_los).push_back(error);
  }
  if (summary.truth_matched > 0) {
    summary.nlos_share = static_cast<double>(nlos_total) / summary.truth_matched;
  }
  summary.range_error = ComputeStats(errors);
  summary.range_error_los = ComputeStats(errors_los);
  summary.range_error_nlos = ComputeStats(errors_nlos);
  summary.has_range_error = summary.range_error.count > 0;

  for (const Anchor& anchor : rec.anchors) {
    AnchorSummary s;
    s.id = anchor.id;
    s.p_w_anchor = anchor.p_w_anchor;
    s.ranges = ranges_by_anchor[anchor.id];
    if (const auto& counts = nlos_by_anchor[anchor.id]; counts.first > 0) {
      s.nlos_share = static_cast<double>(counts.second) / counts.first;
    }
    s.range_error = ComputeStats(errors_by_anchor[anchor.id]);
    summary.anchors.push_back(s);
  }

  std::vector<double> all_keypoints;
  for (const auto& s : rec.vo) {
    if (s.visual()) all_keypoints.push_back(s.keypoints);
  }
  summary.median_keypoints = Median(all_keypoints);

  if (rec.gt.empty()) summary.notes.push_back("no gt.csv: range-error statistics skipped");
  if (missing_z > 0) {
    summary.notes.push_back(
        Printf("%d ranges skipped: GT has no z and meta.yaml no tag_height_m", missing_z));
  }
  if (summary.ranges_outside_gt > 0) {
    summary.notes.push_back(
        Printf("%d ranges outside their agent's GT time span skipped", summary.ranges_outside_gt));
  }
  if (unknown_anchor > 0) {
    summary.notes.push_back(Printf("%d ranges to unknown anchors skipped", unknown_anchor));
  }
  if (!summary.has_truth) summary.notes.push_back("no uwb_truth.csv: NLoS share unknown");
  return summary;
}

std::string FormatSummary(const RecordingSummary& s) {
  std::string out = Printf("agents: %zu", s.agents.size());
  for (size_t i = 0; i < s.agents.size(); ++i) out += (i ? ", " : " (") + s.agents[i].agent;
  out += s.agents.empty() ? "\n" : ")\n";
  for (const AgentSummary& a : s.agents) {
    out += Printf("agent %s: duration %.3f s (%s .. %s)\n", a.agent.c_str(), a.duration_s,
                  FormatSecondsNs(a.t_first_ns).c_str(), FormatSecondsNs(a.t_last_ns).c_str());
    out += Printf("  uwb          %7d ranges   %9.3f Hz, %d anchors, epochs %.3f Hz\n",
                  a.uwb.samples, a.uwb.rate_hz, a.uwb_anchors, a.uwb_epoch_rate_hz);
    out += Printf("  vo           %7d samples  %9.3f Hz", a.vo.samples, a.vo.rate_hz);
    if (a.median_keypoints) {
      out += Printf(", keypoints median %.1f, tracking-loss stretches %d", *a.median_keypoints,
                    a.tracking_loss_stretches);
    }
    out += "\n";
    out += Printf("  gt           %7d samples  %9.3f Hz\n", a.gt.samples, a.gt.rate_hz);
    out += Printf("  imu          %7d samples  %9.3f Hz\n", a.imu.samples, a.imu.rate_hz);
    out += Printf("  inter_agent  %7d ranges   %9.3f Hz\n", a.inter_agent.samples,
                  a.inter_agent.rate_hz);
  }
  out += Printf("anchors: %zu\n", s.anchors.size());
  for (const AnchorSummary& a : s.anchors) {
    out += Printf("  %-12s (%.3f, %.3f, %.3f) m  %7d ranges", a.id.c_str(), a.p_w_anchor.x(),
                  a.p_w_anchor.y(), a.p_w_anchor.z(), a.ranges);
    if (a.nlos_share) out += Printf("  nlos %5.1f%%", 100.0 * *a.nlos_share);
    if (a.range_error.count > 0) out += Printf("  error median %.3f m", a.range_error.median);
    out += "\n";
  }
  out += Printf("uwb ranges: %d", s.uwb_ranges);
  if (s.nlos_share) {
    out += Printf(", nlos %.1f%% of %d with truth", 100.0 * *s.nlos_share, s.truth_matched);
  }
  out += "\n";
  if (s.has_range_error) {
    out += "range error [m] (range - |p_tag - p_anchor|): " + StatsLine(s.range_error) + "\n";
    if (s.range_error_los.count > 0) out += "  LoS:  " + StatsLine(s.range_error_los) + "\n";
    if (s.range_error_nlos.count > 0) out += "  NLoS: " + StatsLine(s.range_error_nlos) + "\n";
  }
  if (s.median_keypoints) out += Printf("vo keypoints: median %.1f\n", *s.median_keypoints);
  for (const std::string& note : s.notes) out += "note: " + note + "\n";
  return out;
}

}  // namespace rovar::io
