// io::CheckRecording's range-consistency rule: a range that breaks the triangle
// inequality against most others of its epoch is a glitch (a warning over 1 %); NLoS
// excess, noise and a clean recording are not.
#include "rovar/io/validate.hpp"

#include <gtest/gtest.h>

#include <Eigen/Core>
#include <cmath>
#include <string>
#include <vector>

namespace rovar::io {
namespace {

// Four anchors on a 10 m square, a tag walking a circle; one epoch of four ranges every
// 0.1 s, each range edited by `edit(epoch, anchor index, true range)`.
template <typename Edit>
Recording Square(const Edit& edit) {
  Recording rec;
  rec.meta.agents = {"a0"};
  const std::vector<Eigen::Vector3d> corners = {
      {0, 0, 2.5}, {10, 0, 2.5}, {10, 10, 2.5}, {0, 10, 2.5}};
  for (size_t i = 0; i < corners.size(); ++i) {
    rec.anchors.push_back({"A" + std::to_string(i), corners[i]});
  }
  for (int k = 0; k < 500; ++k) {
    const double phase = 0.01 * k;
    const Eigen::Vector3d tag(5 + 3 * std::cos(phase), 5 + 3 * std::sin(phase), 1.2);
    for (size_t i = 0; i < corners.size(); ++i) {
      UwbRange r;
      r.t_ns = k * 100'000'000LL + static_cast<int64_t>(i) * 1'000'000;
      r.agent = "a0";
      r.anchor = rec.anchors[i].id;
      r.range_m = edit(k, static_cast<int>(i), (tag - corners[i]).norm());
      rec.uwb.push_back(r);
    }
  }
  return rec;
}

std::vector<RecordingFinding> Inconsistent(const Recording& rec) {
  std::vector<RecordingFinding> out;
  for (const RecordingFinding& f : CheckRecording(rec)) {
    if (f.message.find("cannot be true") != std::string::npos) out.push_back(f);
  }
  return out;
}

TEST(CheckRecording, RangesNoTagPositionExplainsAreAWarning) {
  // One epoch in five has a 60 m range to A2: 100 of 2,000 ranges, all A2's.
  const Recording rec =
      Square([](int k, int i, double r) { return k % 5 == 0 && i == 2 ? r + 60.0 : r; });
  const std::vector<RecordingFinding> found = Inconsistent(rec);
  ASSERT_EQ(found.size(), 1u);
  EXPECT_FALSE(found[0].error);
  EXPECT_EQ(found[0].file, "uwb.csv");
  EXPECT_NE(found[0].message.find("100 ranges (5.0 %)"), std::string::npos) << found[0].message;
  EXPECT_NE(found[0].message.find("(A2 100)"), std::string::npos) << found[0].message;
}

TEST(CheckRecording, NlosExcessNoiseAndAFewGlitchesAreNot) {
  EXPECT_TRUE(Inconsistent(Square([](int, int, double r) { return r; })).empty());
  // A2 always 1.5 m long (NLoS) and every range +-0.2 m: within the tolerance.
  EXPECT_TRUE(Inconsistent(Square([](int k, int i, double r) {
                return r + (i == 2 ? 1.5 : 0.0) + ((k + i) % 2 == 0 ? 0.2 : -0.2);
              })).empty());
  // Ten glitches in 2,000 ranges (0.5 %): under the 1 % that warns.
  EXPECT_TRUE(Inconsistent(Square([](int k, int i, double r) {
                return k % 50 == 0 && i == 1 ? 90.0 : r;
              })).empty());
}

}  // namespace
}  // namespace rovar::io
