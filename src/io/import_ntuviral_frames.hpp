#pragma once
// Internal to the ntuviral importer (src/io/import_ntuviral.cpp): the 4-DoF rigid
// transforms (yaw about z + translation) that relate the Leica, SLAM and anchor frames,
// and their two fits. Lengths in metres, yaw in radians; all frames z up.

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <string>
#include <vector>

namespace rovar::io::ntuviral {

// p' = Rz(yaw) p + t.
struct Rigid4 {
  double yaw = 0.0;
  Eigen::Vector3d t = Eigen::Vector3d::Zero();

  Eigen::Matrix3d R() const {
    return Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  }
  Eigen::Vector3d operator()(const Eigen::Vector3d& p) const { return R() * p + t; }
  Rigid4 After(const Rigid4& inner) const {  // (*this) o inner
    return {yaw + inner.yaw, R() * inner.t + t};
  }
  std::string Describe() const;  // "yaw D deg, t (x, y, z) m"
};

struct PointFitStats {
  int n = 0;
  double rms_xy_m = 0.0;  // residual RMS in x-y
  double rms_z_m = 0.0;   // residual RMS in z
};

// Closed-form least squares dst ~ Rz(yaw) src + t over paired points (n >= 2).
Rigid4 FitPoints(const std::vector<Eigen::Vector3d>& src,
                 const std::vector<Eigen::Vector3d>& dst,
                 PointFitStats* stats);

// One range between a point q given in the frame to fit and an anchor a in the target
// frame: r ~ |T(q) - a|.
struct RangeObs {
  Eigen::Vector3d q = Eigen::Vector3d::Zero();
  Eigen::Vector3d a = Eigen::Vector3d::Zero();
  double r = 0.0;
};

// T from ranges: Huber-robust (0.5 m) Levenberg-Marquardt from 36 yaw seeds (the
// translation seeded to map the points' centroid onto the anchors' centroid in x-y) on an
// even subsample of <= ~4000 ranges, the best seed refined on all. *mad: the median
// absolute deviation of the residuals r - |T(q) - a| at the result.
Rigid4 FitRanges(const std::vector<RangeObs>& obs, double* mad);

}  // namespace rovar::io::ntuviral
