// libFuzzer harness for rovar::ReadRecording (recording_reader.cpp, meta_yaml.cpp, csv.cpp).
//
// A valid copy of data/sample/home-practical-walk, its CSV files cut to their header and
// first kSampleRows rows (the whole sample reads at about 12 inputs/s under ASan; the cut
// one keeps every anchor and agent and reads valid), is made once in a temp folder. Each
// input's first byte picks one of the recording's files, the second byte's parity turns
// ReadOptions::skip_bad_rows on, and the remaining bytes replace that file for one
// ReadRecording call; the file is restored afterwards (removed again when the sample has
// none). Success and rovar::DataError are the accepted outcomes: any other exception
// aborts, so that libFuzzer reports it with the input.

#include <stdlib.h>

#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <optional>
#include <string>

#include "rovar/error.hpp"
#include "rovar/recording.hpp"

namespace {

namespace fs = std::filesystem;

constexpr const char* kFiles[] = {
    "meta.yaml", "anchors.csv",         "uwb.csv",      "vo.csv", "gt.csv",
    "imu.csv",   "inter_agent_uwb.csv", "uwb_truth.csv"};
constexpr size_t kFileCount = sizeof(kFiles) / sizeof(kFiles[0]);
constexpr int kSampleRows = 40;

[[noreturn]] void Fail(const std::string& what) {
  std::fprintf(stderr, "fuzz_recording: %s\n", what.c_str());
  std::abort();
}

void WriteBytes(const fs::path& path, const char* data, size_t size) {
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out.write(data, static_cast<std::streamsize>(size));
  if (!out) Fail("cannot write " + path.string());
}

// The first `lines` lines of `text`.
std::string Head(const std::string& text, int lines) {
  size_t end = 0;
  for (int i = 0; i < lines && end < text.size(); ++i) {
    end = text.find('\n', end);
    end = end == std::string::npos ? text.size() : end + 1;
  }
  return text.substr(0, end);
}

// The temp recording folder and the sample's bytes of each file (none when absent).
class Fixture {
 public:
  Fixture() {
    char pattern[] = "/tmp/rovar-fuzz-recording-XXXXXX";
    if (::mkdtemp(pattern) == nullptr) Fail("mkdtemp failed");
    dir_ = pattern;
    const fs::path sample = fs::path(ROVAR_SOURCE_DIR) / "data/sample/home-practical-walk";
    for (size_t i = 0; i < kFileCount; ++i) {
      std::ifstream in(sample / kFiles[i], std::ios::binary);
      if (!in) continue;
      const std::string text(std::istreambuf_iterator<char>(in), {});
      original_[i] = fs::path(kFiles[i]).extension() == ".csv" ? Head(text, 1 + kSampleRows) : text;
      WriteBytes(dir_ / kFiles[i], original_[i]->data(), original_[i]->size());
    }
    if (!original_[0]) Fail("no sample recording at " + sample.string());
    try {
      rovar::ReadRecording(dir_.string());
    } catch (const rovar::DataError& e) {
      Fail(std::string("the sample copy does not read: ") + e.what());
    }
  }
  ~Fixture() {
    std::error_code ec;
    fs::remove_all(dir_, ec);
  }

  const fs::path& dir() const { return dir_; }

  void Replace(size_t file, const uint8_t* data, size_t size) {
    WriteBytes(dir_ / kFiles[file], reinterpret_cast<const char*>(data), size);
  }
  void Restore(size_t file) {
    if (original_[file]) {
      WriteBytes(dir_ / kFiles[file], original_[file]->data(), original_[file]->size());
    } else {
      std::error_code ec;
      fs::remove(dir_ / kFiles[file], ec);
      if (ec) Fail("cannot remove " + (dir_ / kFiles[file]).string());
    }
  }

 private:
  fs::path dir_;
  std::optional<std::string> original_[kFileCount];
};

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  static Fixture fixture;
  if (size < 2) return 0;
  const size_t file = data[0] % kFileCount;
  rovar::ReadOptions options;
  options.skip_bad_rows = (data[1] & 1) != 0;
  fixture.Replace(file, data + 2, size - 2);
  try {
    rovar::ReadReport report;
    rovar::ReadRecording(fixture.dir().string(), options, &report);
  } catch (const rovar::DataError&) {
    // Rejected input: the expected outcome for most inputs.
  } catch (const std::exception& e) {
    Fail(std::string("non-DataError exception reading ") + kFiles[file] + ": " + e.what());
  } catch (...) {
    Fail(std::string("unknown exception reading ") + kFiles[file]);
  }
  fixture.Restore(file);
  return 0;
}
