#include "rovar/sim/vo_report.hpp"

// Each case is simulated twice on the same motion (same seed): camera "render" (the
// front end on rendered frames) and camera "model" (the formula). M statistics per
// sample, bright / dim by the lighting at the GT position of the sample time (the same
// rule for both sources); VO-alone ATE by baselines::VoOnly (start-aligned) pooled over
// its poses; resets: the front end's count, and for the formula the VO-frame jumps that
// vo::BodyDeltas detects. The keypoint fit takes every tracked rendered frame of every
// case (turn rate and speed fitted only when running is among the cases).

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <limits>
#include <sstream>

#include "rovar/baselines/vo_only.hpp"
#include "rovar/error.hpp"
#include "rovar/eval/metrics.hpp"
#include "rovar/sim/environment.hpp"
#include "rovar/sim/simulator.hpp"
#include "rovar/vo/vo_deltas.hpp"

namespace rovar::sim {
namespace {

constexpr double kNan = std::numeric_limits<double>::quiet_NaN();
constexpr int kLossKeypoints = 100;

struct Case {
  std::string environment, path, motion;
};

double MedianOrNan(std::vector<double> v) {
  return v.empty() ? kNan : eval::ComputeStats(std::move(v)).median;
}

VoReportRow Measure(const Case& c,
                    const std::string& source,
                    const Environment& environment,
                    const Recording& rec,
                    const VoReportOptions& options) {
  VoReportRow row;
  row.case_name = c.environment + " " + c.path + " " + c.motion;
  row.source = source;
  std::vector<double> bright, dim;
  int tracked = 0;
  for (const std::string& agent : rec.Agents()) {
    const std::vector<GtSample> gt = eval::GtOfAgent(rec, agent);
    std::vector<VoSample> vo;
    for (const VoSample& s : rec.vo) {
      if (s.agent != agent) continue;
      vo.push_back(s);
      ++row.frames;
      tracked += s.keypoints >= kLossKeypoints ? 1 : 0;
      Eigen::Vector2d p;
      std::optional<double> z;
      if (!eval::InterpolateGt(gt, s.t_ns, 0.1, &p, &z)) continue;
      const double lighting = environment.LightingAt(p, rec.meta.conditions);
      if (lighting >= options.bright_lighting) bright.push_back(s.keypoints);
      if (lighting <= options.dim_lighting) dim.push_back(s.keypoints);
    }
    if (source == "formula") {
      for (const vo::VoDelta& d : vo::BodyDeltas(vo)) row.resets += d.reset ? 1 : 0;
    }
  }
  row.tracked = row.frames > 0 ? static_cast<double>(tracked) / row.frames : 0.0;
  row.n_bright = static_cast<int>(bright.size());
  row.n_dim = static_cast<int>(dim.size());
  row.m_bright = MedianOrNan(std::move(bright));
  row.m_dim = MedianOrNan(std::move(dim));
  const eval::ErrorStats ate =
      eval::ComputeStats(eval::PooledAteErrors(baselines::VoOnly(rec), rec));
  row.ate_median = ate.median;
  row.ate_p90 = ate.p90;
  return row;
}

std::string Fixed(double v, int decimals) {
  if (!std::isfinite(v)) return "-";
  char text[32];
  std::snprintf(text, sizeof(text), "%.*f", decimals, v);
  return text;
}

}  // namespace

bool VoReportOptions::IsValid(std::string* error) const {
  std::string why;
  if (orb_features < 50 || orb_features > 10000) {
    why = "orb_features must be 50..10000";
  } else if (!(dim_lighting >= 0.0) || !(bright_lighting <= 1.0) ||
             !(dim_lighting < bright_lighting)) {
    why = "need 0 <= dim_lighting < bright_lighting <= 1";
  } else if (std::string render_error; !render.IsValid(&render_error)) {
    why = "render: " + render_error;
  }
  if (error) *error = why.empty() ? "" : "VoReportOptions: " + why;
  return why.empty();
}

VoReport BuildVoReport(const UwbModelParams& uwb,
                       const VoModelParams& base,
                       const VoReportOptions& options) {
  std::string error;
  if (!options.IsValid(&error)) throw DataError(error);
  std::vector<Case> cases;
  cases.push_back({"office-1", "corridor", "walk"});
  if (!options.quick) {
    cases.push_back({"office-1", "corridor", "run"});
    cases.push_back({"office-2", "hall_loop", "walk"});
    cases.push_back({"home", "living_kitchen", "walk"});
  }
  VoReport report;
  std::vector<KeypointObservation> observations;
  bool running = false;
  int sequence = 0;
  for (const Case& c : cases) {
    const Environment environment = LoadEnvironment(
        (std::filesystem::path(options.environments_dir) / (c.environment + ".yaml")).string());
    SimOptions sim;
    sim.conditions = "practical";
    sim.motion = c.motion;
    sim.path = c.path;
    sim.seed = options.seed;
    Recording formula = Simulate(environment, uwb, base, sim);
    report.rows.push_back(Measure(c, "formula", environment, formula, options));

    sim.camera = "render";
    sim.rendered.frontend.num_features = options.orb_features;
    sim.rendered.render.params = options.render;
    if (options.progress) {
      const std::string name = c.environment + " " + c.path + " " + c.motion;
      sim.rendered.progress = [&options, name](const std::string& line) {
        options.progress(name + ": " + line);
      };
    }
    RenderedVoReport rendered;
    const Recording rec = Simulate(environment, uwb, base, sim, &rendered);
    VoReportRow row = Measure(c, "rendered", environment, rec, options);
    for (const auto& [agent, r] : rendered) {
      row.resets += r.resets;
      row.ms_per_frame = r.render_ms + r.track_ms;
      for (KeypointObservation o : r.observations) {
        o.sequence = sequence;
        observations.push_back(o);
      }
      ++sequence;
    }
    report.rows.push_back(row);
    running = running || c.motion == "run";
  }
  KeypointFitOptions fit_options;
  fit_options.fit_speed = running;
  double texture_lo = 1.0, texture_hi = 0.0;
  for (const KeypointObservation& o : observations) {
    texture_lo = std::min(texture_lo, o.texture);
    texture_hi = std::max(texture_hi, o.texture);
  }
  fit_options.fit_texture = texture_hi - texture_lo >= 0.1;
  report.fitted = FitKeypointModel(observations, base, fit_options, &report.fit);
  std::ostringstream note;
  note << "fit: " << report.fit.observations << " tracked rendered frames, rms of log M "
       << Fixed(report.fit.rms_log, 3) << " (per frame " << Fixed(report.fit.frame_noise_log, 3)
       << ", slow " << Fixed(report.fit.scene_noise_log, 3) << ")"
       << (running ? "" : "; blur_speed_scale fixed (no running case)")
       << (fit_options.fit_texture ? "" : "; texture_floor fixed (one texture level)");
  report.notes.push_back(note.str());
  report.notes.push_back("practical conditions, 1 agent, 1 lap, seed " +
                         std::to_string(options.seed) + ", ORB budget " +
                         std::to_string(options.orb_features) +
                         "; bright = lighting >= " + Fixed(options.bright_lighting, 2) +
                         ", dim = lighting <= " + Fixed(options.dim_lighting, 2) +
                         " at the GT position; paper Fig. 5: ~570 bright, ~250 dim matches");
  return report;
}

std::string FormatVoReport(const VoReport& report) {
  std::ostringstream out;
  char line[256];
  std::snprintf(line, sizeof(line), "%-30s %-9s %6s %7s %6s %8s %6s %6s %7s %6s %6s\n", "case",
                "source", "frames", "tracked", "resets", "M bright", "M dim", "n dim", "ATE med",
                "p90", "ms/fr");
  out << line;
  for (const VoReportRow& r : report.rows) {
    std::snprintf(line, sizeof(line), "%-30s %-9s %6d %7s %6d %8s %6s %6d %7s %6s %6s\n",
                  r.case_name.c_str(), r.source.c_str(), r.frames, Fixed(r.tracked, 3).c_str(),
                  r.resets, Fixed(r.m_bright, 0).c_str(), Fixed(r.m_dim, 0).c_str(), r.n_dim,
                  Fixed(r.ate_median, 3).c_str(), Fixed(r.ate_p90, 3).c_str(),
                  r.source == "rendered" ? Fixed(r.ms_per_frame, 1).c_str() : "-");
    out << line;
  }
  out << "\nformula keypoint curve fitted to the rendered front end:\n" << report.fit.summary;
  for (const std::string& note : report.notes) out << "- " << note << "\n";
  return out.str();
}

}  // namespace rovar::sim
