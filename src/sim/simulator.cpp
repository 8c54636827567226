// The simulator: environment + motion + UWB channel + VO model -> Recording.
//
// Agents "a0", "a1", "a2" walk (or run) the same path; odd agents traverse it reversed,
// agent k starts k * agent_start_spacing_s after t = 0 and its streams cover exactly its
// motion: from its start to its last GT sample. Randomness: every agent has its own mt19937_64
// streams (motion, UWB, VO) seeded by std::seed_seq from (seed, agent index, stream id);
// inter-agent ranges have one more stream. So the same options give an identical recording, and
// changing one agent or one stream leaves the others alone.
//
// Streams:
//   gt        every 1 / gt_rate_hz, (x, y, z = tag height).
//   uwb       epochs every 1 / uwb_rate_hz; in an epoch the anchors of
//             AnchorsFor(conditions) are ranged in file order, anchor j at
//             epoch + j / (rate * n_anchors), each with the tag where it is at that
//             instant. Link from WallMap::Link, observation from
//             UwbChannelModel::Sample; nullopt (under sensitivity) means no range. The
//             rx power is marked derived (the writer leaves it out, the reader recomputes
//             it from C and N). One UwbRangeTruth row per range.
//   vo        every 1 / vo_rate_hz (CameraTruthAlong: the true motion and the lighting,
//             dimmed under practical, and texture where the agent is): camera "model",
//             VoSimulator::Step; camera "render", the frame rendered by StereoRenderer
//             (texture seed = seed, noise seed from the agent's VO stream) and tracked by
//             vo::StereoFrontend, its poses and M from the first initialisation on.
//   inter     on request: on the global epoch grid (t = e / uwb_rate_hz), one range per
//             pair of agents both moving, sampled by the channel model over the link
//             between their tags (LoS noise, NLoS bias through walls, drop-outs).
// Every stream is sorted by (t, agent, anchor / peer).

#include "rovar/sim/simulator.hpp"

#include <glog/logging.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <optional>
#include <sstream>
#include <tuple>
#include <vector>

#include "rovar/error.hpp"
#include "rovar/eval/metrics.hpp"
#include "rovar/sim/motion.hpp"
#include "rovar/sim/wall_map.hpp"

namespace rovar::sim {
namespace {

enum class Stream : uint32_t { kMotion = 1, kUwb = 2, kVo = 3, kInterAgent = 4, kImu = 5 };

std::mt19937_64 StreamRng(uint64_t seed, uint32_t agent_index, Stream stream) {
  std::seed_seq seq{static_cast<uint32_t>(seed & 0xffffffffu), static_cast<uint32_t>(seed >> 32),
                    agent_index, static_cast<uint32_t>(stream)};
  return std::mt19937_64(seq);
}

// Time of tick k of a grid starting at start_ns with the given rate (no drift).
int64_t Tick(int64_t start_ns, int64_t k, double rate_hz) {
  return start_ns + static_cast<int64_t>(std::llround(static_cast<double>(k) * 1e9 / rate_hz));
}

std::string AgentId(int k) { return "a" + std::to_string(k); }

bool Finite(double v) { return std::isfinite(v); }

// meta.yaml's source: "simulator", with the options that no other meta key records where
// they are not the defaults, so that the recording says how it was made.
std::string SourceOf(const SimOptions& options) {
  std::ostringstream extra;  // ", path hall_loop, 2 laps, ..."
  if (!options.path.empty()) extra << ", path " << options.path;
  if (options.laps != 1) extra << ", " << options.laps << " laps";
  if (options.camera != "model") extra << ", camera " << options.camera;
  if (options.imu_rate_hz > 0.0) extra << ", IMU " << options.imu_rate_hz << " Hz";
  if (options.range_error_time_constant_s > 0.0) {
    extra << ", range memory " << options.range_error_time_constant_s << " s";
  }
  const std::string listed = extra.str();
  return listed.empty() ? "simulator" : "simulator (" + listed.substr(2) + ")";
}

// The agent's vo.csv stream from rendered frames tracked by the ORB front end.
std::vector<VoSample> RenderedVo(const StereoRenderer& renderer,
                                 const std::vector<VoTruth>& truths,
                                 const RenderedVoOptions& options,
                                 const std::string& agent,
                                 int64_t first_index,
                                 bool write_frames,
                                 RenderedVoAgentReport* report) {
  vo::StereoFrontend frontend(renderer.camera(), options.frontend);
  std::vector<vo::FrontendResult> results;
  results.reserve(truths.size());
  std::vector<double> keypoints;
  double render_ms = 0.0, track_ms = 0.0;
  int written = 0;
  const size_t step = std::max<size_t>(1, truths.size() / 10);
  for (size_t k = 0; k < truths.size(); ++k) {
    const auto t0 = std::chrono::steady_clock::now();
    const StereoFrame frame = renderer.Render(truths[k], first_index + static_cast<int64_t>(k));
    const auto t1 = std::chrono::steady_clock::now();
    results.push_back(frontend.Track(truths[k].t_ns, frame.left, frame.right));
    const auto t2 = std::chrono::steady_clock::now();
    render_ms += std::chrono::duration<double, std::milli>(t1 - t0).count();
    track_ms += std::chrono::duration<double, std::milli>(t2 - t1).count();
    const vo::FrontendResult& r = results.back();
    if (r.state == vo::TrackingState::kTracking) {
      keypoints.push_back(r.keypoints);
      KeypointObservation o;
      o.lighting = truths[k].lighting;
      o.texture = truths[k].texture;
      o.yaw_rate_rps = truths[k].yaw_rate_rps;
      o.speed_mps = truths[k].speed_mps;
      o.keypoints = r.keypoints;
      o.sequence = static_cast<int>(first_index >> 32);
      report->observations.push_back(o);
    }
    if (write_frames && written < options.frames_max &&
        static_cast<int>(k) % options.frames_every == 0) {
      WriteStereoPng(frame, options.frames_dir);
      ++written;
    }
    if (options.progress && ((k + 1) % step == 0 || k + 1 == truths.size())) {
      std::ostringstream line;
      line << agent << ": frame " << k + 1 << "/" << truths.size() << " ("
           << std::lround(100.0 * (k + 1) / truths.size()) << "%), M " << r.keypoints << ", "
           << vo::TrackingStateName(r.state);
      options.progress(line.str());
    }
  }
  report->frames = static_cast<int>(truths.size());
  report->tracked = static_cast<int>(keypoints.size());
  report->resets = frontend.resets();
  report->median_keypoints = keypoints.empty() ? 0.0 : eval::ComputeStats(keypoints).median;
  if (!truths.empty()) {
    report->render_ms = render_ms / truths.size();
    report->track_ms = track_ms / truths.size();
  }
  return vo::ToVoSamples(results, agent);
}

}  // namespace

bool RenderedVoOptions::IsValid(std::string* error) const {
  std::string why;
  if (!camera.IsValid(&why) || !render.IsValid(&why) || !frontend.IsValid(&why)) {
  } else if (frames_max < 0) {
    why = "rendered: frames_max must be >= 0";
  } else if (frames_every < 1) {
    why = "rendered: frames_every must be >= 1";
  }
  if (error) *error = why;
  return why.empty();
}

bool SimOptions::IsValid(std::string* error) const {
  std::ostringstream why;
  std::string rendered_error;
  if (conditions != "favorable" && conditions != "practical") {
    why << "conditions must be favorable or practical, got '" << conditions << "'";
  } else if (motion != "walk" && motion != "run") {
    why << "motion must be walk or run, got '" << motion << "'";
  } else if (agents < 1 || agents > 3) {
    why << "agents must be 1..3, got " << agents;
  } else if (laps < 1 || laps > 1000) {
    why << "laps must be 1..1000, got " << laps;
  } else if (!Finite(uwb_rate_hz) || uwb_rate_hz <= 0.0 || uwb_rate_hz > 200.0) {
    why << "uwb_rate_hz must be in (0, 200], got " << uwb_rate_hz;
  } else if (!Finite(vo_rate_hz) || vo_rate_hz <= 0.0 || vo_rate_hz > 200.0) {
    why << "vo_rate_hz must be in (0, 200], got " << vo_rate_hz;
  } else if (!Finite(gt_rate_hz) || gt_rate_hz <= 0.0 || gt_rate_hz > 1000.0) {
    why << "gt_rate_hz must be in (0, 1000], got " << gt_rate_hz;
  } else if (!Finite(agent_start_spacing_s) || agent_start_spacing_s < 0.0 ||
             agent_start_spacing_s > 3600.0) {
    why << "agent_start_spacing_s must be in [0, 3600], got " << agent_start_spacing_s;
  } else if (camera != "model" && camera != "render" && camera != "none") {
    why << "camera must be model, render or none, got '" << camera << "'";
  } else if (!(imu_rate_hz >= 0.0) || imu_rate_hz > 2000.0) {
    why << "imu_rate_hz must be in [0, 2000], got " << imu_rate_hz;
  } else if (!(range_error_time_constant_s >= 0.0) || range_error_time_constant_s > 3600.0) {
    why << "range_error_time_constant_s must be in [0, 3600], got " << range_error_time_constant_s;
  } else if (imu_rate_hz > 0.0 && !imu.IsValid(&rendered_error)) {
    why << rendered_error;
  } else if (camera == "render" && !rendered.IsValid(&rendered_error)) {
    why << rendered_error;
  }
  const std::string message = why.str();
  if (error != nullptr) *error = message;
  return message.empty();
}

Recording Simulate(const Environment& environment,
                   const UwbModelParams& uwb_params,
                   const VoModelParams& vo_params,
                   const SimOptions& options,
                   RenderedVoReport* rendered_report) {
  std::string error;
  if (!options.IsValid(&error)) throw DataError("", 0, 0, "simulator options", error);
  if (!uwb_params.IsValid(&error)) throw DataError("", 0, 0, "UWB model parameters", error);
  if (!vo_params.IsValid(&error)) throw DataError("", 0, 0, "VO model parameters", error);

  const Path* path = options.path.empty()
                         ? (environment.paths.empty() ? nullptr : &environment.paths.front())
                         : environment.FindPath(options.path);
  if (path == nullptr) {
    std::string known;
    for (const auto& p : environment.paths) known += (known.empty() ? "" : ", ") + p.name;
    throw DataError(environment.file, 0, 0, "paths",
                    "no path '" + options.path + "' (known: " + known + ")");
  }
  for (size_t i = 0; i < environment.walls.size(); ++i) {
    const std::string& material = environment.walls[i].material;
    if (uwb_params.materials.count(material) == 0) {
      throw DataError(environment.file, 0, 0, "walls[" + std::to_string(i) + "].material",
                      "material '" + material + "' is not in the UWB model parameters");
    }
  }

  std::optional<StereoRenderer> renderer;
  if (options.camera == "render") {
    vo::StereoCamera camera = options.rendered.camera;
    camera.rate_hz = options.vo_rate_hz;
    RenderOptions render = options.rendered.render;
    render.conditions = options.conditions;
    render.texture_seed = options.seed;
    render.noise_seed = options.seed;
    renderer.emplace(environment, camera, render);
  }
  if (rendered_report != nullptr) rendered_report->clear();

  const WallMap wall_map(environment);
  const UwbChannelModel channel(uwb_params);
  const double tag_z = environment.tag_height_m;

  Recording rec;
  rec.anchors = environment.AnchorsFor(options.conditions);
  const size_t n_anchors = rec.anchors.size();

  RecordingMeta& meta = rec.meta;
  meta.source = SourceOf(options);
  meta.environment = environment.name;
  meta.environment_set = environment.set;
  meta.conditions = options.conditions;
  meta.motion = options.motion;
  meta.seed = options.seed;
  meta.uwb_rate_hz = options.uwb_rate_hz;
  meta.vo_rate_hz = options.camera == "none" ? 0.0 : options.vo_rate_hz;
  meta.gt_rate_hz = options.gt_rate_hz;
  meta.prf_mhz = uwb_params.prf_mhz;
  meta.tag_height_m = tag_z;
  meta.p_b_tag = Eigen::Vector3d::Zero();
  if (options.conditions == "practical") {
    for (const auto& move : environment.nlos_moves) meta.nlos_anchors.push_back(move.anchor);
    for (const auto& zone : environment.dim_zones) {
      LightingZone lz;
      lz.name = zone.name;
      lz.min_xy = zone.min_xy;
      lz.max_xy = zone.max_xy;
      lz.lighting = zone.lighting;
      meta.lighting_zones.push_back(lz);
    }
  }

  std::vector<AgentMotion> motions;
  motions.reserve(static_cast<size_t>(options.agents));
  std::vector<int64_t> ends;  // per agent: its last GT sample
  for (int k = 0; k < options.agents; ++k) {
    const std::string id = AgentId(k);
    meta.agents.push_back(id);
    const auto index = static_cast<uint32_t>(k);

    MotionOptions motion_options;
    motion_options.gait = options.motion;
    motion_options.reverse = (k % 2 == 1);
    motion_options.start_offset_s = k * options.agent_start_spacing_s;
    motion_options.laps = options.laps;
    std::mt19937_64 motion_rng = StreamRng(options.seed, index, Stream::kMotion);
    motions.emplace_back(*path, motion_options, motion_rng);
    const AgentMotion& motion = motions.back();
    const int64_t start = motion.start_ns();

    // Ground truth; the agent's streams end with its last GT sample.
    int64_t end = start;
    for (int64_t i = 0;; ++i) {
      const int64_t t = Tick(start, i, options.gt_rate_hz);
      if (t > motion.end_ns()) break;
      const MotionState s = motion.At(t);
      rec.gt.push_back({t, id, s.x, s.y, tag_z});
      end = t;
    }
    ends.push_back(end);

    // UWB ranges to the anchors, in turn within each epoch.
    std::mt19937_64 uwb_rng = StreamRng(options.seed, index, Stream::kUwb);
    const double slot_rate_hz = options.uwb_rate_hz * static_cast<double>(n_anchors);
    std::vector<RangeErrorMemory> memories(n_anchors,
                                           RangeErrorMemory(options.range_error_time_constant_s));
    for (int64_t e = 0;; ++e) {
      const int64_t epoch = Tick(start, e, options.uwb_rate_hz);
      if (epoch > end) break;
      for (size_t j = 0; j < n_anchors; ++j) {
        const int64_t t = Tick(epoch, static_cast<int64_t>(j), slot_rate_hz);
        if (t > end) break;
        const MotionState s = motion.At(t);
        const Anchor& anchor = rec.anchors[j];
        const LinkGeometry link =
            wall_map.Link(Eigen::Vector3d(s.x, s.y, tag_z), anchor.p_w_anchor);
        const std::optional<UwbObservation> obs = channel.Sample(link, uwb_rng, &memories[j], t);
        if (!obs) continue;  // under the receiver's sensitivity: the exchange failed
        UwbRange range;
        range.t_ns = t;
        range.agent = id;
        range.anchor = anchor.id;
        range.range_m = obs->range_m;
        range.cir_power = obs->cir_power;
        range.preamble_count = obs->preamble_count;
        range.rx_power_dbm = obs->rx_power_dbm;
        range.rx_power_derived = true;
        range.fp_power_dbm = obs->fp_power_dbm;
        rec.uwb.push_back(range);
        rec.uwb_truth.push_back({t, id, anchor.id, link.nlos, link.walls_crossed, link.distance_m});
      }
    }

    // Visual odometry.
    std::mt19937_64 vo_seed_rng = StreamRng(options.seed, index, Stream::kVo);
    const std::vector<VoTruth> truths =
        CameraTruthAlong(environment, motion, options.conditions, options.vo_rate_hz, end);
    if (renderer) {
      // Frame indices (which seed the sensor noise) are disjoint per agent.
      RenderedVoAgentReport agent_report;
      const std::vector<VoSample> samples =
          RenderedVo(*renderer, truths, options.rendered, id, static_cast<int64_t>(k) << 32,
                     k == 0 && !options.rendered.frames_dir.empty(), &agent_report);
      rec.vo.insert(rec.vo.end(), samples.begin(), samples.end());
      if (rendered_report != nullptr) (*rendered_report)[id] = agent_report;
    } else if (options.camera == "model") {
      VoSimulator vo(vo_params, id, vo_seed_rng());
      for (const VoTruth& truth : truths) {
        VoSample sample = vo.Step(truth);
        sample.t_ns = truth.t_ns;
        sample.agent = id;
        rec.vo.push_back(sample);
      }
    }

    if (options.imu_rate_hz > 0.0) {
      ImuModelParams imu = options.imu;
      imu.rate_hz = options.imu_rate_hz;
      std::mt19937_64 imu_rng = StreamRng(options.seed, index, Stream::kImu);
      const std::vector<ImuSample> samples = SimulateImu(motion, id, end, imu, imu_rng);
      rec.imu.insert(rec.imu.end(), samples.begin(), samples.end());
    }
  }

  // Inter-agent ranges on the global epoch grid.
  if (options.inter_agent_ranges && options.agents > 1) {
    std::mt19937_64 rng =
        StreamRng(options.seed, static_cast<uint32_t>(options.agents), Stream::kInterAgent);
    const int64_t last_end = *std::max_element(ends.begin(), ends.end());
    for (int64_t e = 0;; ++e) {
      const int64_t t = Tick(0, e, options.uwb_rate_hz);
      if (t > last_end) break;
      for (size_t i = 0; i < motions.size(); ++i) {
        for (size_t j = i + 1; j < motions.size(); ++j) {
          const AgentMotion& mi = motions[i];
          const AgentMotion& mj = motions[j];
          if (t < mi.start_ns() || t > ends[i] || t < mj.start_ns() || t > ends[j]) continue;
          const MotionState si = mi.At(t), sj = mj.At(t);
          const LinkGeometry link =
              wall_map.Link(Eigen::Vector3d(si.x, si.y, tag_z), Eigen::Vector3d(sj.x, sj.y, tag_z));
          const std::optional<UwbObservation> obs = channel.Sample(link, rng);
          if (!obs) continue;
          rec.inter_agent.push_back(
              {t, AgentId(static_cast<int>(i)), AgentId(static_cast<int>(j)), obs->range_m});
        }
      }
    }
  }

  // Sort every stream by (t, agent, anchor / peer).
  std::sort(rec.gt.begin(), rec.gt.end(), [](const GtSample& a, const GtSample& b) {
    return std::tie(a.t_ns, a.agent) < std::tie(b.t_ns, b.agent);
  });
  std::sort(rec.vo.begin(), rec.vo.end(), [](const VoSample& a, const VoSample& b) {
    return std::tie(a.t_ns, a.agent) < std::tie(b.t_ns, b.agent);
  });
  std::sort(rec.imu.begin(), rec.imu.end(), [](const ImuSample& a, const ImuSample& b) {
    return std::tie(a.t_ns, a.agent) < std::tie(b.t_ns, b.agent);
  });
  std::sort(rec.uwb.begin(), rec.uwb.end(), [](const UwbRange& a, const UwbRange& b) {
    return std::tie(a.t_ns, a.agent, a.anchor) < std::tie(b.t_ns, b.agent, b.anchor);
  });
  std::sort(rec.uwb_truth.begin(), rec.uwb_truth.end(),
            [](const UwbRangeTruth& a, const UwbRangeTruth& b) {
              return std::tie(a.t_ns, a.agent, a.anchor) < std::tie(b.t_ns, b.agent, b.anchor);
            });
  std::sort(rec.inter_agent.begin(), rec.inter_agent.end(),
            [](const InterAgentRange& a, const InterAgentRange& b) {
              return std::tie(a.t_ns, a.agent, a.peer) < std::tie(b.t_ns, b.agent, b.peer);
            });
  VLOG(1) << "simulated " << environment.name << " (" << options.conditions << ", "
          << options.motion << ", " << options.agents << " agents): " << rec.uwb.size()
          << " ranges, " << rec.vo.size() << " VO frames, " << rec.gt.size() << " GT samples";
  return rec;
}

}  // namespace rovar::sim
