// meta.yaml: strict loading, errors naming file/line/key, deterministic writing and
// the load -> save -> load == round trip (STYLE.md section 5).

#include "rovar/io/meta_yaml.hpp"

#include <gtest/gtest.h>

#include "io/io_test_util.hpp"

namespace rovar::io {
namespace {

using rovar::testing::FixtureDir;
using rovar::testing::Has;
using rovar::testing::ReadFile;
using rovar::testing::TempDir;

std::string MetaError(const std::string& text) {
  try {
    ParseRecordingMeta(text, "meta.yaml");
  } catch (const DataError& e) {
    return e.what();
  }
  ADD_FAILURE() << "no DataError for:\n" << text;
  return "";
}

TEST(MetaYaml, ReadsTheFixture) {
  const RecordingMeta meta = ReadRecordingMeta(FixtureDir() + "/meta.yaml");
  EXPECT_EQ(meta.format_version, 1);
  EXPECT_EQ(meta.source, "simulator");
  EXPECT_EQ(meta.environment, "office-1");
  EXPECT_EQ(meta.environment_set, "trained");
  EXPECT_EQ(meta.conditions, "practical");
  EXPECT_EQ(meta.motion, "walk");
  EXPECT_EQ(meta.seed, 42u);
  EXPECT_EQ(meta.uwb_rate_hz, 15.0);
  EXPECT_EQ(meta.vo_rate_hz, 30.0);
  EXPECT_EQ(meta.gt_rate_hz, 50.0);
  EXPECT_EQ(meta.prf_mhz, 64.0);
  EXPECT_EQ(meta.tag_height_m, 1.2);
  EXPECT_EQ(meta.p_b_tag, Eigen::Vector3d(0, 0, 0.1));
  EXPECT_EQ(meta.nlos_anchors, std::vector<std::string>{"A3"});
  ASSERT_EQ(meta.lighting_zones.size(), 1u);
  EXPECT_EQ(meta.lighting_zones[0].name, "dim");
  EXPECT_EQ(meta.lighting_zones[0].max_xy, Eigen::Vector2d(4, 3));
  EXPECT_EQ(meta.lighting_zones[0].lighting, 0.2);
  EXPECT_EQ(meta.agents, (std::vector<std::string>{"p1", "p2"}));
}

TEST(MetaYaml, SaveIsCanonicalAndRoundTrips) {
  const std::string fixture = ReadFile(FixtureDir() + "/meta.yaml");
  const RecordingMeta meta = ParseRecordingMeta(fixture, "meta.yaml");
  EXPECT_EQ(FormatRecordingMeta(meta), fixture);

  RecordingMeta odd;
  odd.source = "TUM RGB-D: fr1 \"xyz\"\\";
  odd.environment = "null";
  odd.seed = 18446744073709551615u;
  odd.uwb_rate_hz = 0.1 + 0.2;  // needs 17 digits
  odd.tag_height_m = -0.0;
  odd.tag_height_sigma_m = 0.05;
  odd.prf_mhz = 16.0;
  odd.p_b_tag = {1e-7, -3.5, 9.999999999999998};
  odd.lighting_zones.push_back({"zone: a #1", {-1, -2}, {3, 4}, 1.0});
  odd.agents = {"a:1", "-b", "3"};
  TempDir dir;
  WriteRecordingMeta(odd, dir.File("meta.yaml"));
  const RecordingMeta back = ReadRecordingMeta(dir.File("meta.yaml"));
  EXPECT_TRUE(back == odd) << ReadFile(dir.File("meta.yaml"));
  EXPECT_EQ(FormatRecordingMeta(back), ReadFile(dir.File("meta.yaml")));

  RecordingMeta minimal;
  EXPECT_TRUE(ParseRecordingMeta(FormatRecordingMeta(minimal), "m") == minimal);
  EXPECT_TRUE(ParseRecordingMeta("format_version: 1\n", "m") == minimal);
  RecordingMeta changed = minimal;
  changed.lighting_zones.push_back({});
  EXPECT_FALSE(changed == minimal);
}

TEST(MetaYaml, UnknownAndDuplicateKeys) {
  std::string error = MetaError("format_version: 1\nsorce: simulator\n");
  EXPECT_TRUE(Has(error, "meta.yaml:2:1 (sorce): unknown key 'sorce'"));
  EXPECT_TRUE(Has(error, "expected one of: format_version, source"));
  error = MetaError("format_version: 1\nrates:\n  uwb_hz: 15\n  imu_hz: 200\n");
  EXPECT_TRUE(Has(error, "meta.yaml:4:3 (rates.imu_hz): unknown key"));
  error = MetaError("format_version: 1\nseed: 1\nseed: 2\n");
  EXPECT_TRUE(Has(error, "meta.yaml:3:1 (seed): duplicate key"));
  error = MetaError(
      "format_version: 1\nlighting_zones:\n  - {name: a, min: [0, 0], max: [1, 1], lux: 3}\n");
  EXPECT_TRUE(Has(error, "(lighting_zones[0].lux): unknown key"));
}

TEST(MetaYaml, IllTypedValuesNameTheKey) {
  EXPECT_TRUE(Has(MetaError("format_version: 1\nseed: abc\n"),
                  "meta.yaml:2:7 (seed): expected an unsigned 64-bit integer, got 'abc'"));
  EXPECT_TRUE(Has(MetaError("format_version: 1\nseed: -1\n"), "(seed)"));
  EXPECT_TRUE(Has(MetaError("format_version: 1\nrates:\n  vo_hz: [30]\n"),
                  "meta.yaml:3:10 (rates.vo_hz): expected a finite number, got a sequence"));
  EXPECT_TRUE(Has(MetaError("format_version: 1\nrates:\n  vo_hz: -3\n"), "(rates.vo_hz)"));
  EXPECT_TRUE(Has(MetaError("format_version: 1\ntag_height_m: .nan\n"),
                  "(tag_height_m): expected a finite number"));
  EXPECT_TRUE(Has(MetaError("format_version: 1\ntag_height_sigma_m: 0.1\n"),
                  "meta.yaml:2:21 (tag_height_sigma_m): needs tag_height_m"));
  EXPECT_TRUE(Has(MetaError("format_version: 1\ntag_height_m: 1\ntag_height_sigma_m: 0\n"),
                  "(tag_height_sigma_m): must be > 0"));
  EXPECT_TRUE(Has(MetaError("format_version: 1\np_b_tag: [0, 0]\n"),
                  "(p_b_tag): expected a sequence of 3 numbers"));
  EXPECT_TRUE(Has(MetaError("format_version: 1\np_b_tag: [0, x, 0]\n"), "(p_b_tag[1])"));
  EXPECT_TRUE(Has(MetaError("format_version: 1\nsource: [a, b]\n"), "(source): expected a string"));
  EXPECT_TRUE(
      Has(MetaError("format_version: 1\nsource:\n"), "(source): expected a string, got null"));
  EXPECT_TRUE(Has(MetaError("format_version: 1\nagents: p1\n"), "(agents): expected a sequence"));
  EXPECT_TRUE(Has(MetaError("format_version: 1\nagents: [p1, p1]\n"), "(agents[1]): duplicate id"));
  EXPECT_TRUE(Has(MetaError("format_version: 1\nnlos_anchors: [a b]\n"),
                  "(nlos_anchors[0]): expected an id"));
  EXPECT_TRUE(Has(MetaError("format_version: 1\nprf_mhz: 32\n"), "(prf_mhz): expected 16 or 64"));
  EXPECT_TRUE(Has(MetaError("format_version: 1\nmotion: crawl\n"),
                  "(motion): expected one of: walk, run, got 'crawl'"));
  EXPECT_TRUE(
      Has(MetaError("format_version: 1\nconditions: favourable\n"), "favorable, practical"));
  EXPECT_TRUE(Has(
      MetaError("format_version: 1\nlighting_zones:\n  - {name: a, min: [0, 0], max: [1, 1]}\n"),
      "(lighting_zones[0].lighting): missing key"));
  EXPECT_TRUE(Has(MetaError("format_version: 1\nlighting_zones:\n"
                            "  - {name: a, min: [0, 0], max: [1, 1], lighting: 1.5}\n"),
                  "expected a value in [0, 1]"));
  EXPECT_TRUE(Has(MetaError("format_version: 1\nlighting_zones:\n"
                            "  - {name: a, min: [2, 0], max: [1, 1], lighting: 1}\n"),
                  "max must be >= min"));
}

TEST(MetaYaml, FormatVersionRequired) {
  EXPECT_TRUE(Has(MetaError("source: simulator\n"), "(format_version): missing required key"));
  EXPECT_TRUE(Has(MetaError("format_version: 2\n"),
                  "meta.yaml:1:17 (format_version): unsupported format_version 2"));
  EXPECT_TRUE(Has(MetaError("format_version: one\n"), "(format_version): expected an integer"));
  EXPECT_TRUE(Has(MetaError(""), "meta.yaml: empty file"));
  EXPECT_TRUE(Has(MetaError("- 1\n- 2\n"), "meta.yaml:1:1: expected a mapping"));
  EXPECT_TRUE(Has(MetaError("format_version: 1\n---\nformat_version: 1\n"),
                  "expected one YAML document, got several"));
}

TEST(MetaYaml, SyntaxErrorsBecomeDataErrorsWithLine) {
  const std::string error = MetaError("format_version: 1\nrates: {uwb_hz: 15\nprf_mhz: 64\n");
  EXPECT_TRUE(Has(error, "meta.yaml:"));
  EXPECT_TRUE(Has(error, "YAML: "));
  try {
    ParseRecordingMeta("format_version: 1\nagents: [a, b\n", "m.yaml");
    FAIL();
  } catch (const DataError& e) {
    EXPECT_EQ(e.file(), "m.yaml");
    EXPECT_GE(e.line(), 2);
  }
}

}  // namespace
}  // namespace rovar::io
