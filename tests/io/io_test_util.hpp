#pragma once
// Helpers for the io tests: a scratch copy of the valid fixture recording
// (tests/data/io/valid_small) that a test edits line by line, and a substring check.

#include <gtest/gtest.h>

#include <filesystem>
#include <sstream>
#include <string>
#include <vector>

#include "rovar/error.hpp"
#include "rovar/recording.hpp"
#include "testing/temp_dir.hpp"

namespace rovar::testing {

inline std::string FixtureDir() { return SourcePath("tests/data/io/valid_small"); }

inline std::vector<std::string> FixtureFiles() {
  return {"anchors.csv",         "uwb.csv",       "vo.csv",   "gt.csv", "imu.csv",
          "inter_agent_uwb.csv", "uwb_truth.csv", "meta.yaml"};
}

inline ::testing::AssertionResult Has(const std::string& text, const std::string& part) {
  if (text.find(part) != std::string::npos) return ::testing::AssertionSuccess();
  return ::testing::AssertionFailure() << "\"" << text << "\" does not contain \"" << part << "\"";
}

// A copy of the fixture recording in a temp folder.
class FixtureCopy {
 public:
  FixtureCopy() {
    for (const std::string& name : FixtureFiles()) {
      std::filesystem::copy_file(FixtureDir() + "/" + name, dir_.File(name));
    }
  }
  const std::string& path() const { return dir_.path(); }
  std::string File(const std::string& name) const { return dir_.File(name); }

  void Set(const std::string& name, const std::string& contents) const {
    WriteFile(dir_.File(name), contents);
  }
  void Remove(const std::string& name) const { std::filesystem::remove(dir_.File(name)); }
  // Replaces 1-based line `line` of `name` (line 1 is the header).
  void ReplaceLine(const std::string& name, int line, const std::string& text) const {
    std::vector<std::string> lines = Lines(name);
    lines.at(line - 1) = text;
    SetLines(name, lines);
  }
  void AppendLine(const std::string& name, const std::string& text) const {
    std::vector<std::string> lines = Lines(name);
    lines.push_back(text);
    SetLines(name, lines);
  }
  std::vector<std::string> Lines(const std::string& name) const {
    std::istringstream in(ReadFile(dir_.File(name)));
    std::vector<std::string> lines;
    for (std::string line; std::getline(in, line);) lines.push_back(line);
    return lines;
  }

  // The DataError message of reading this folder ("" plus a test failure if none).
  std::string ReadError(const ReadOptions& options = {}) const {
    try {
      ReadRecording(path(), options);
    } catch (const DataError& e) {
      return e.what();
    }
    ADD_FAILURE() << "expected a DataError reading " << path();
    return "";
  }

 private:
  void SetLines(const std::string& name, const std::vector<std::string>& lines) const {
    std::string text;
    for (const std::string& line : lines) text += line + "\n";
    WriteFile(dir_.File(name), text);
  }
  TempDir dir_;
};

}  // namespace rovar::testing
