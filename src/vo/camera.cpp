#include "rovar/vo/camera.hpp"

#include <cmath>
#include <sstream>

namespace rovar::vo {

bool StereoCamera::IsValid(std::string* error) const {
  std::ostringstream why;
  if (width < 16 || height < 16 || width > 8192 || height > 8192) {
    why << "image size must be 16..8192 px, got " << width << " x " << height;
  } else if (!(fx > 0.0) || !(fy > 0.0) || !std::isfinite(fx) || !std::isfinite(fy)) {
    why << "focal lengths must be positive, got fx " << fx << ", fy " << fy;
  } else if (!std::isfinite(cx) || !std::isfinite(cy) || cx < 0.0 || cy < 0.0 || cx > width ||
             cy > height) {
    why << "principal point (" << cx << ", " << cy << ") must lie in the image";
  } else if (!fisheye_k.allFinite()) {
    why << "fisheye_k must be finite";
  } else if (!(baseline_m > 0.0) || baseline_m > 2.0) {
    why << "baseline_m must be in (0, 2], got " << baseline_m;
  } else if (!(height_m > 0.0) || height_m > 10.0) {
    why << "height_m must be in (0, 10], got " << height_m;
  } else if (!(rate_hz > 0.0) || rate_hz > 1000.0) {
    why << "rate_hz must be in (0, 1000], got " << rate_hz;
  }
  const std::string message = why.str();
  if (error != nullptr) *error = message.empty() ? "" : "StereoCamera: " + message;
  return message.empty();
}

}  // namespace rovar::vo
