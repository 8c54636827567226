// Robustness of every reader: truncations of valid files at every byte offset, seeded
// random bytes and random mutations (byte flips, deleted/duplicated/swapped lines,
// injected tokens). Each input must either read fine or throw rovar::DataError; never
// crash, never another exception type. A recording that reads fine must also write and
// read back, and write again byte-identically.

#include <gtest/gtest.h>

#include <cstdio>
#include <random>

#include "io/io_test_util.hpp"
#include "rovar/io/meta_yaml.hpp"
#include "rovar/recording.hpp"
#include "rovar/trajectory.hpp"

namespace rovar {
namespace {

using testing::FixtureCopy;
using testing::FixtureDir;
using testing::FixtureFiles;
using testing::ReadFile;
using testing::TempDir;
using testing::WriteFile;

constexpr int kRandomCases = 200;

std::string Printable(const std::string& bytes) {
  std::string out;
  for (unsigned char c : bytes) {
    if (c == '\n') {
      out += "\\n\n";
    } else if (c >= 0x20 && c < 0x7f) {
      out += static_cast<char>(c);
    } else {
      char buf[8];
      std::snprintf(buf, sizeof(buf), "\\x%02x", c);
      out += buf;
    }
  }
  return out;
}

// Runs `read`; true if it succeeded, false on DataError, a test failure otherwise.
template <typename Read>
bool ReadsOrDataError(Read read, const std::string& label, const std::string& input) {
  try {
    read();
    return true;
  } catch (const DataError&) {
    return false;
  } catch (const std::exception& e) {
    ADD_FAILURE() << label << ": non-DataError exception: " << e.what() << "\ninput:\n"
                  << Printable(input);
  } catch (...) {
    ADD_FAILURE() << label << ": unknown exception\ninput:\n" << Printable(input);
  }
  return false;
}

std::vector<std::string> SplitLines(const std::string& text) {
  std::vector<std::string> lines;
  size_t start = 0;
  while (start < text.size()) {
    const size_t end = text.find('\n', start);
    lines.push_back(
        text.substr(start, end == std::string::npos ? std::string::npos : end - start + 1));
    if (end == std::string::npos) break;
    start = end + 1;
  }
  return lines;
}

// One random mutation of `text`, or random bytes.
std::string Mutate(const std::string& text, std::mt19937_64& rng) {
  auto pick = [&](size_t n) { return n == 0 ? size_t{0} : static_cast<size_t>(rng() % n); };
  const int kind = static_cast<int>(rng() % 8);
  if (kind == 0) {  // random bytes, half of the time biased towards CSV/YAML syntax
    const bool biased = rng() % 2;
    const std::string alphabet = "0123456789.,-+e\n\r :[]{}#\"'&*!|>%@`~naifA1p";
    std::string out(pick(400), '\0');
    for (char& c : out) c = biased ? alphabet[pick(alphabet.size())] : static_cast<char>(rng());
    return out;
  }
  std::string out = text;
  const int edits = 1 + static_cast<int>(rng() % 4);
  for (int e = 0; e < edits; ++e) {
    std::vector<std::string> lines = SplitLines(out);
    switch (kind) {
      case 1:  // flip a byte to any value
        if (!out.empty()) out[pick(out.size())] = static_cast<char>(rng());
        continue;
      case 2: {  // replace a byte with a syntax character
        const std::string special = ",\n.-e9 :#[\"\r\t";
        if (!out.empty()) out[pick(out.size())] = special[pick(special.size())];
        continue;
      }
      case 3:
        if (!lines.empty()) lines.erase(lines.begin() + pick(lines.size()));
        break;
      case 4:
        if (!lines.empty()) {
          const size_t i = pick(lines.size());
          lines.insert(lines.begin() + i, lines[i]);
        }
        break;
      case 5:
        if (lines.size() > 1) std::swap(lines[pick(lines.size())], lines[pick(lines.size())]);
        break;
      case 6: {  // inject a troublesome token
        const char* tokens[] = {"nan",
                                "inf",
                                "-1",
                                "1e999",
                                "",
                                ",",
                                "A9",
                                "p1",
                                "1e-400",
                                "99999999999999999999",
                                "0.0000000001",
                                "\xEF\xBB\xBF",
                                "- ",
                                "*x",
                                "&x ",
                                "{",
                                "]",
                                "?",
                                "!!binary "};
        out.insert(pick(out.size() + 1), tokens[pick(sizeof(tokens) / sizeof(tokens[0]))]);
        continue;
      }
      default:  // delete a byte range
        if (!out.empty()) {
          const size_t at = pick(out.size());
          out.erase(at, 1 + pick(8));
        }
        continue;
    }
    out.clear();
    for (const std::string& line : lines) out += line;
  }
  return out;
}

// Reads `folder`; when that works, checks write -> read -> write is byte-identical.
// Returns whether the folder read fine.
bool CheckRecording(const FixtureCopy& folder, const std::string& label, const std::string& input) {
  Recording rec;
  if (!ReadsOrDataError([&] { rec = ReadRecording(folder.path()); }, label, input)) return false;
  TempDir once, twice;
  WriteRecording(rec, once.path());
  Recording back;
  if (!ReadsOrDataError([&] { back = ReadRecording(once.path()); }, label + " reread", input)) {
    ADD_FAILURE() << label << ": written recording does not read back:\n" << Printable(input);
    return true;
  }
  WriteRecording(back, twice.path());
  for (const std::string& name : FixtureFiles()) {
    if (!std::filesystem::exists(once.File(name))) continue;
    EXPECT_EQ(ReadFile(twice.File(name)), ReadFile(once.File(name))) << label << " " << name;
  }
  return true;
}

TEST(Fuzz, RecordingFilesTruncatedAtEveryOffset) {
  for (const std::string& name : FixtureFiles()) {
    FixtureCopy folder;
    const std::string valid = ReadFile(folder.File(name));
    for (size_t n = 0; n < valid.size(); ++n) {
      const std::string truncated = valid.substr(0, n);
      folder.Set(name, truncated);
      CheckRecording(folder, name + " truncated at " + std::to_string(n), truncated);
      if (HasFailure()) return;  // one reported input is enough
    }
  }
}

TEST(Fuzz, RecordingFilesRandomBytesAndMutations) {
  std::mt19937_64 rng(42);
  int accepted = 0;
  for (const std::string& name : FixtureFiles()) {
    FixtureCopy folder;
    const std::string valid = ReadFile(folder.File(name));
    for (int i = 0; i < kRandomCases; ++i) {
      const std::string input = Mutate(valid, rng);
      folder.Set(name, input);
      accepted += CheckRecording(folder, name + " case " + std::to_string(i), input);
      if (HasFailure()) return;
    }
  }
  // Some mutations (a deleted data row, a changed digit) keep the recording valid.
  EXPECT_GT(accepted, 0);
}

TEST(Fuzz, SkipBadRowsNeverThrowsForRowDamage) {
  std::mt19937_64 rng(7);
  ReadOptions options;
  options.skip_bad_rows = true;
  FixtureCopy folder;
  const std::string valid = ReadFile(folder.File("uwb.csv"));
  const std::string header = valid.substr(0, valid.find('\n') + 1);
  for (int i = 0; i < kRandomCases; ++i) {
    // Keep the header intact: then only rows can be bad, and bad rows are skipped.
    const std::string input = header + Mutate(valid.substr(header.size()), rng);
    folder.Set("uwb.csv", input);
    ReadReport report;
    try {
      const Recording rec = ReadRecording(folder.path(), options, &report);
      EXPECT_EQ(static_cast<int>(rec.uwb.size()), report.rows_read.at("uwb.csv"));
    } catch (const std::exception& e) {
      ADD_FAILURE() << e.what() << "\ninput:\n" << Printable(input);
    }
  }
}

TEST(Fuzz, MetaYaml) {
  const std::string valid = ReadFile(FixtureDir() + "/meta.yaml");
  std::mt19937_64 rng(43);
  auto check = [&](const std::string& input, const std::string& label) {
    RecordingMeta meta;
    if (!ReadsOrDataError([&] { meta = io::ParseRecordingMeta(input, "meta.yaml"); }, label,
                          input)) {
      return;
    }
    // What parses must survive save -> load unchanged.
    const std::string saved = io::FormatRecordingMeta(meta);
    RecordingMeta back;
    ASSERT_TRUE(
        ReadsOrDataError([&] { back = io::ParseRecordingMeta(saved, "saved"); }, label, saved));
    EXPECT_TRUE(back == meta) << label << "\n" << Printable(input) << "\nsaved:\n" << saved;
  };
  for (size_t n = 0; n < valid.size(); ++n) check(valid.substr(0, n), "truncated");
  for (int i = 0; i < kRandomCases; ++i) check(Mutate(valid, rng), "case " + std::to_string(i));
  check(std::string(5000, '['), "deep flow nesting");
  check(std::string(3000, '-') + " x", "dashes");
  check("a: &a [*a]\n", "self alias");
}

TEST(Fuzz, Tum) {
  const std::string valid =
      "# t x y z qx qy qz qw\n"
      "1305031102.160407 1.344379 0.627206 1.661754 0.658249 0.611043 -0.294444 -0.326553\n"
      "1305031102.194330,1.343641,0.626458,1.652408,0.657327,0.613265,-0.295150,-0.323593\n"
      "1.305031102226738e+09 1.338382 0.625665 1.641460 0.657713 0.615255 -0.294626 -0.319485\n";
  TempDir dir;
  const std::string path = dir.File("f.tum");
  std::mt19937_64 rng(44);
  auto check = [&](const std::string& input, const std::string& label) {
    WriteFile(path, input);
    ReadsOrDataError([&] { ReadTum(path, "a"); }, label, input);
  };
  for (size_t n = 0; n <= valid.size(); ++n) check(valid.substr(0, n), "truncated");
  for (int i = 0; i < kRandomCases; ++i) check(Mutate(valid, rng), "case " + std::to_string(i));
}

}  // namespace
}  // namespace rovar
