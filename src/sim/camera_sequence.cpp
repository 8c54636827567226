// Camera truth along an agent's motion, rendered sequences and PNG clips
// (camera_render.hpp).

#include <glog/logging.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <opencv2/imgcodecs.hpp>

#include "rovar/error.hpp"
#include "rovar/sim/camera_render.hpp"

namespace rovar::sim {
namespace {

bool Finite(double v) { return std::isfinite(v); }

}  // namespace

std::vector<VoTruth> CameraTruthAlong(const Environment& environment,
                                      const AgentMotion& motion,
                                      const std::string& conditions,
                                      double rate_hz,
                                      int64_t end_ns) {
  if (!Finite(rate_hz) || rate_hz <= 0.0 || rate_hz > 1000.0) {
    throw DataError("", 0, 0, "rate_hz", "camera rate must be in (0, 1000] Hz");
  }
  if (conditions != "favorable" && conditions != "practical") {
    throw DataError("", 0, 0, "conditions",
                    "conditions must be favorable or practical, got '" + conditions + "'");
  }
  const int64_t start = motion.start_ns();
  const int64_t end = end_ns < 0 ? motion.end_ns() : std::min(end_ns, motion.end_ns());
  std::vector<VoTruth> out;
  for (int64_t k = 0;; ++k) {
    const int64_t t =
        start + static_cast<int64_t>(std::llround(static_cast<double>(k) * 1e9 / rate_hz));
    if (t > end) break;
    const MotionState s = motion.At(t);
    VoTruth truth;
    truth.t_ns = t;
    truth.x = s.x;
    truth.y = s.y;
    truth.yaw = s.yaw;
    truth.speed_mps = s.speed_mps;
    truth.yaw_rate_rps = s.yaw_rate_rps;
    truth.lighting = environment.LightingAt(Eigen::Vector2d(s.x, s.y), conditions);
    truth.texture = environment.TextureAt(Eigen::Vector2d(s.x, s.y));
    out.push_back(truth);
  }
  return out;
}

int64_t RenderSequence(const StereoRenderer& renderer,
                       const std::vector<VoTruth>& truths,
                       const FrameCallback& on_frame,
                       int64_t first_index) {
  CHECK(on_frame) << "RenderSequence needs a callback";
  int64_t rendered = 0;
  for (size_t k = 0; k < truths.size(); ++k) {
    const StereoFrame frame = renderer.Render(truths[k], first_index + static_cast<int64_t>(k));
    ++rendered;
    if (!on_frame(frame)) break;
  }
  return rendered;
}

int64_t RenderSequence(const Environment& environment,
                       const vo::StereoCamera& camera,
                       const RenderOptions& options,
                       const AgentMotion& motion,
                       const FrameCallback& on_frame) {
  const StereoRenderer renderer(environment, camera, options);
  const std::vector<VoTruth> truths =
      CameraTruthAlong(environment, motion, options.conditions, camera.rate_hz);
  return RenderSequence(renderer, truths, on_frame);
}

void WriteStereoPng(const StereoFrame& frame, const std::string& dir) {
  std::error_code ec;
  std::filesystem::create_directories(dir, ec);
  if (ec) throw DataError(dir, 0, 0, "", "cannot create folder: " + ec.message());
  char name[32];
  const cv::Mat* images[2] = {&frame.left, &frame.right};
  const char* sides[2] = {"left", "right"};
  for (int side = 0; side < 2; ++side) {
    std::snprintf(name, sizeof(name), "/%s_%06lld.png", sides[side],
                  static_cast<long long>(frame.index));
    const std::string path = dir + name;
    bool ok = false;
    try {
      ok = !images[side]->empty() && cv::imwrite(path, *images[side]);
    } catch (const cv::Exception& e) {
      throw DataError(path, 0, 0, "", std::string("cannot write PNG: ") + e.what());
    }
    if (!ok) throw DataError(path, 0, 0, "", "cannot write PNG");
  }
}

int WriteClip(const std::vector<StereoFrame>& frames,
              const std::string& dir,
              int every,
              int max_frames) {
  if (every < 1 || max_frames < 0) {
    throw DataError("", 0, 0, "clip", "every must be >= 1 and max_frames >= 0");
  }
  int written = 0;
  for (const StereoFrame& frame : frames) {
    if (written >= max_frames) break;
    if (frame.index % every != 0) continue;
    WriteStereoPng(frame, dir);
    ++written;
  }
  return written;
}

}  // namespace rovar::sim
