#include <gtest/gtest.h>

#include <algorithm>

#include "rovar/error.hpp"
#include "rovar/trackers/tracker.hpp"

namespace rovar {
namespace {

TEST(TrackerRegistry, BuiltinsAreRegisteredOnce) {
  RegisterBuiltinTrackers();
  RegisterBuiltinTrackers();  // idempotent
  const auto names = TrackerRegistry::Instance().Names();
  ASSERT_FALSE(names.empty());
  EXPECT_EQ(names.front(), "rf");
  EXPECT_EQ(std::count(names.begin(), names.end(), "vo"), 1);
  EXPECT_EQ(TrackerRegistry::Instance().Create("vo")->Name(), "vo");
  EXPECT_FALSE(TrackerRegistry::Instance().Description("vo").empty());
}

TEST(TrackerRegistry, UnknownNameListsTheKnownOnes) {
  RegisterBuiltinTrackers();
  try {
    TrackerRegistry::Instance().Create("nope");
    FAIL() << "expected DataError";
  } catch (const DataError& e) {
    EXPECT_NE(std::string(e.what()).find("nope"), std::string::npos);
    EXPECT_NE(std::string(e.what()).find("vo"), std::string::npos);
  }
}

TEST(TrackerRegistry, UnknownSettingsAreRejected) {
  RegisterBuiltinTrackers();
  EXPECT_THROW(TrackerRegistry::Instance().Create("vo", {{"selector", "x"}}), DataError);
  EXPECT_THROW(TrackerRegistry::Instance().Create("rf", {{"bogus", "1"}}), DataError);
  EXPECT_THROW(TrackerRegistry::Instance().Create("rf", {{"selector", "/nonexistent.yml"}}),
               DataError);
  EXPECT_THROW(TrackerRegistry::Instance().Create("rf", {{"map", "config/environments/home.yaml"}}),
               DataError)
      << "the map serves the anchor selector";
  EXPECT_EQ(TrackerRegistry::Instance().Create("rf")->Name(), "rf");
}

}  // namespace
}  // namespace rovar
