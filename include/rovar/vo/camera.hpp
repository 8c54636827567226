#pragma once
// The camera of an agent, shared by the renderer (rovar/sim/camera_render.hpp) and the
// stereo front end (rovar/vo/stereo_frontend.hpp).
//
// Frames. Body: x forward, y left, z up; its yaw is the agent's heading in the world
// x-y plane. Camera (OpenCV): z forward (optical axis), x right, y down. The left camera
// sits at the body origin, height_m above the floor, looking along body x with no pitch
// or roll:
//   R_body_cam = [ 0  0  1 ]     (camera z -> body x, camera x -> body -y,
//                [-1  0  0 ]      camera y -> body -z)
//                [ 0 -1  0 ]
// The right camera is baseline_m along the left camera's +x (to the agent's right).
// Image coordinates are pixels, (0, 0) the centre of the top-left pixel.

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <string>

namespace rovar::vo {

enum class CameraModel {
  kPinhole,  // rectified: u = fx x/z + cx, v = fy y/z + cy
  kFisheye,  // Kannala-Brandt equidistant (OpenCV cv::fisheye, T265-like), k1..k4
};

struct StereoCamera {
  CameraModel model = CameraModel::kPinhole;
  int width = 848, height = 800;  // the T265's image size
  double fx = 424.0, fy = 424.0;  // px (pinhole: 90 deg horizontal field of view)
  double cx = 423.5, cy = 399.5;  // px
  Eigen::Vector4d fisheye_k = Eigen::Vector4d::Zero();  // cv::fisheye D, kFisheye only
  double baseline_m = 0.064;                            // T265: 64 mm
  double height_m = 1.6;                                // above the floor (a headset)
  double rate_hz = 30.0;

  bool IsValid(std::string* error) const;
};

// R_body_cam above.
inline Eigen::Matrix3d RotationBodyFromCamera() {
  Eigen::Matrix3d r;
  r << 0, 0, 1, -1, 0, 0, 0, -1, 0;
  return r;
}

// The left camera's pose in the world for a body at (x, y, yaw) on the floor plane.
inline Eigen::Isometry3d WorldFromLeftCamera(double x,
                                             double y,
                                             double yaw,
                                             const StereoCamera& camera) {
  Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
  t.linear() = Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()).toRotationMatrix() *
               RotationBodyFromCamera();
  t.translation() = Eigen::Vector3d(x, y, camera.height_m);
  return t;
}

}  // namespace rovar::vo
