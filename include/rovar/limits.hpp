#pragma once
// The physical bounds rovar accepts, in one place: every reader (recording CSV files,
// meta.yaml, TUM), the stream's line parser and the online inputs check values against
// these before anything downstream sees them, so that no value a computation could
// overflow on (a squared 1e160 is inf) ever reaches it. A value outside is a DataError
// naming file, line, column and field (readers) or a rejected, counted line (stream).
//
// They are bounds of the physically possible, not of the plausible: coordinates are
// Earth-scale (UTM and ECEF fit), a UWB radio reaches under 300 m (a setting:
// ReadOptions::max_range_m, OnlineInputOptions::max_range_m), a tag sits within 10 m of its body's
// origin. What is plausible for one recording (anchors spread in the plane, the tag height against
// the ranges, the streams' time bases) is checked against the recording itself
// (rovar/io/validate.hpp).

namespace rovar::limits {

// |x|, |y|, |z| of anchors, GT, VO poses, TUM poses, lighting zones and the tag height, m.
inline constexpr double kMaxCoordinateM = 1e7;
// The default largest UWB / inter-agent range, m (ranges must be > 0).
inline constexpr double kDefaultMaxRangeM = 300.0;
// |p_b_tag| components: the tag's lever arm in the body frame, m.
inline constexpr double kMaxLeverArmM = 10.0;
// meta.yaml rates, Hz.
inline constexpr double kMaxRateHz = 1e4;
// |yaw| of a VO pose, rad (unwrapped yaws are fine; beyond this a double has lost the
// precision a heading needs).
inline constexpr double kMaxYawRad = 1e6;
// IMU: |acceleration| components, m/s^2 (100 g), and |angular rate| components, rad/s.
inline constexpr double kMaxAccelerationMps2 = 1e3;
inline constexpr double kMaxAngularRateRadps = 1e2;
// Received / first-path power, dBm, and the DW1000 CIR power and preamble count.
inline constexpr double kMinPowerDbm = -300.0;
inline constexpr double kMaxPowerDbm = 100.0;
inline constexpr double kMaxCirPower = 1e12;

}  // namespace rovar::limits
