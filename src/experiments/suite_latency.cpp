// The suite's latency stage: the paper's Table 3 (per-epoch fusion latency, model size,
// parameters) and Fig. 12 (the VO front end's time per frame against the ORB budget),
// measured here, on one core, on a recording of the main stage and on frames rendered in
// office-1. Wall-clock figures depend on the machine and its load: the report says which.
#include <algorithm>
#include <chrono>
#include <filesystem>
#include <limits>
#include <opencv2/core.hpp>

#include "plot.hpp"
#include "rovar/error.hpp"
#include "rovar/eval/metrics.hpp"
#include "rovar/graph/graph_inputs.hpp"
#include "rovar/learned/fusion_model.hpp"
#include "rovar/sim/camera_render.hpp"
#include "rovar/sim/motion.hpp"
#include "rovar/trackers/graph_tracker.hpp"
#include "rovar/trackers/rf_tracker.hpp"
#include "rovar/vo/stereo_frontend.hpp"
#include "suite_internal.hpp"

namespace rovar::experiments {

namespace fs = std::filesystem;

namespace {

using Clock = std::chrono::steady_clock;

double Ms(Clock::time_point a, Clock::time_point b) {
  return std::chrono::duration<double, std::milli>(b - a).count();
}

LatencyRow Row(const std::string& name, std::vector<double> ms) {
  std::sort(ms.begin(), ms.end());
  LatencyRow row;
  row.name = name;
  row.samples = static_cast<int>(ms.size());
  if (!ms.empty()) {
    row.median_ms = eval::Percentile(ms, 50);
    row.p99_ms = eval::Percentile(ms, 99);
  }
  return row;
}

// Per node: the network's step (encoder + FusionModel::Step), for the first agent.
std::vector<double> StepTimes(const std::string& model_file,
                              const std::vector<graph::NodeInput>& inputs,
                              const std::vector<std::string>& anchors,
                              int64_t* parameters) {
  learned::FusionModel model = learned::FusionModel::Load(model_file);
  *parameters = model.parameter_count();
  learned::FeatureEncoder encoder(model.config().Features(), anchors);
  std::vector<double> ms;
  const std::string agent = inputs.empty() ? "" : inputs.front().agent;
  for (const graph::NodeInput& input : inputs) {
    if (input.agent != agent) continue;
    const Clock::time_point a = Clock::now();
    const learned::NodeFeatures f = encoder.Encode(input);
    model.Step(f);
    const Clock::time_point b = Clock::now();
    if (f.has_reference) ms.push_back(Ms(a, b));
  }
  return ms;
}

std::string FileSize(const std::string& path) {
  const double bytes = static_cast<double>(fs::file_size(path));
  return bytes >= 1e6 ? Fixed(bytes / 1e6, 2) + " MB" : Fixed(bytes / 1e3, 1) + " KB";
}

}  // namespace

LatencyResult RunLatencyStage(const SuiteContext& context, const SuiteRecording& sample) {
  const SuiteOptions& options = context.options();
  LatencyResult out;
  out.recording = sample.name;
  const int previous_threads = cv::getNumThreads();
  cv::setNumThreads(1);  // one core, as the paper's per-epoch figures

  // Fig. 12: the ORB front end on rendered stereo frames, per budget.
  context.Progress("latency", 0, 3, "rendering frames for the front end");
  const sim::Environment& office = context.Environment("office-1");
  std::mt19937_64 rng(options.seed + 400);
  const sim::AgentMotion motion(office.paths.front(), {}, rng);
  sim::RenderOptions render;
  render.params =
      sim::LoadRenderParams((fs::path(options.config_dir) / "sim" / "camera_render.yaml").string());
  const vo::StereoCamera camera;
  std::vector<sim::StereoFrame> frames;
  const int n_frames = options.quick ? 30 : 90;
  sim::RenderSequence(office, camera, render, motion, [&](const sim::StereoFrame& frame) {
    frames.push_back(frame);
    return static_cast<int>(frames.size()) < n_frames;
  });
  for (const int budget : {500, 900, 1500, 2000}) {
    vo::StereoFrontendOptions frontend_options;
    frontend_options.num_features = budget;
    vo::StereoFrontend frontend(camera, frontend_options);
    std::vector<double> ms;
    double keypoints = 0.0;
    int tracked = 0;
    for (const sim::StereoFrame& frame : frames) {
      const vo::FrontendResult r = frontend.Track(frame.truth.t_ns, frame.left, frame.right);
      ms.push_back(r.times.total_ms);
      keypoints += r.keypoints;
      tracked += r.state == vo::TrackingState::kTracking ? 1 : 0;
    }
    FrontEndPoint p;
    p.budget = budget;
    const LatencyRow row = Row("", ms);
    p.median_ms = row.median_ms;
    p.p99_ms = row.p99_ms;
    p.keypoints = frames.empty() ? 0.0 : keypoints / frames.size();
    p.tracked = frames.empty() ? 0.0 : static_cast<double>(tracked) / frames.size();
    out.frontend.push_back(p);
  }
  context.Progress("latency", 1, 3, std::to_string(frames.size()) + " frames x 4 ORB budgets");

  // Table 3 on the sample recording.
  const Recording& recording = sample.recording;
  {
    const TrackerConfig config = context.Config("rf", recording);
    const Clock::time_point a = Clock::now();
    const Trajectories rf = RunTracker("rf", config, recording);
    const double total = Ms(a, Clock::now());
    size_t epochs = 0;
    for (const auto& [agent, t] : rf) epochs += t.points.size();
    LatencyRow row;
    row.name = "rf (selection + multilateration; mean per epoch, the whole tracker)";
    row.samples = static_cast<int>(epochs);
    row.median_ms = epochs > 0 ? total / epochs : 0.0;
    row.model = FileSize(options.selector) + " (selector)";
    out.rows.push_back(row);
  }
  for (const FrontEndPoint& p : out.frontend) {
    if (p.budget != 900) continue;
    LatencyRow row;
    row.name = "vo (ORB stereo front end per frame, 900 features)";
    row.samples = static_cast<int>(frames.size());
    row.median_ms = p.median_ms;
    row.p99_ms = p.p99_ms;
    out.rows.push_back(row);
  }
  if (options.learned) {
    TrackerAnchorSelection selection;
    selection.Load("experiment", {{"selector", options.selector}});
    graph::GraphInputOptions input_options;
    input_options.select = selection.Select();
    const std::vector<graph::NodeInput> selected = graph::BuildNodeInputs(recording, input_options);
    const std::vector<graph::NodeInput> all = graph::BuildNodeInputs(recording, {});
    std::vector<std::string> anchors;
    for (const Anchor& a : recording.anchors) anchors.push_back(a.id);
    int64_t parameters = 0;
    LatencyRow bb =
        Row("bb (BlackBoxNet step)", StepTimes(options.bb_net, all, anchors, &parameters));
    bb.model = FileSize(options.bb_net);
    bb.parameters = parameters;
    const std::vector<double> steps = StepTimes(options.net, selected, anchors, &parameters);
    LatencyRow net = Row("rovar-net (FusionNet step)", steps);
    net.model = FileSize(options.net);
    net.parameters = parameters;
    context.Progress("latency", 2, 3, "the networks' steps");
    // rovar: the network's step and the window's update of the same node.
    TrackerConfig config = context.Config("rovar", recording);
    std::unique_ptr<Tracker> tracker = TrackerRegistry::Instance().Create("rovar", config);
    tracker->Track(recording);
    const auto* graph = dynamic_cast<const GraphTracker*>(tracker.get());
    std::vector<double> fused;
    if (graph != nullptr) {
      const std::vector<double>& update = graph->report().update_ms;
      for (double u : update) fused.push_back(u + net.median_ms);
    }
    LatencyRow rovar = Row("rovar (FusionNet step median + window update)", fused);
    rovar.model = net.model;
    rovar.parameters = parameters;
    out.rows.push_back(bb);
    out.rows.push_back(net);
    out.rows.push_back(rovar);
  }
  context.Progress("latency", 3, 3, "Table 3 on " + sample.name);
  cv::setNumThreads(previous_threads);
  return out;
}

}  // namespace rovar::experiments
