// libFuzzer harness for meta.yaml (src/io/meta_yaml.cpp): rovar::io::ParseRecordingMeta on
// the input must succeed or throw rovar::DataError; a parsed RecordingMeta must format,
// parse back equal, and format again to the same bytes (load -> save -> load, and save is
// byte-deterministic). Anything else aborts, so that libFuzzer reports it.

#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <string>

#include "rovar/error.hpp"
#include "rovar/io/meta_yaml.hpp"
#include "rovar/recording.hpp"

namespace {

[[noreturn]] void Fail(const std::string& what) {
  std::fprintf(stderr, "fuzz_meta_yaml: %s\n", what.c_str());
  std::abort();
}

void RoundTrip(const rovar::RecordingMeta& meta) {
  const std::string formatted = rovar::io::FormatRecordingMeta(meta);
  rovar::RecordingMeta again;
  try {
    again = rovar::io::ParseRecordingMeta(formatted, "formatted.yaml");
  } catch (const rovar::DataError& e) {
    Fail(std::string("formatted meta does not parse: ") + e.what() + "\n" + formatted);
  }
  if (!(again == meta)) Fail("round trip changed the meta:\n" + formatted);
  if (rovar::io::FormatRecordingMeta(again) != formatted) {
    Fail("formatting is not deterministic:\n" + formatted);
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  rovar::RecordingMeta meta;
  try {
    meta = rovar::io::ParseRecordingMeta(text, "meta.yaml");
  } catch (const rovar::DataError&) {
    return 0;  // rejected input
  } catch (const std::exception& e) {
    Fail(std::string("non-DataError exception: ") + e.what());
  } catch (...) {
    Fail("unknown exception");
  }
  try {
    RoundTrip(meta);
  } catch (const std::exception& e) {
    Fail(std::string("exception in the round trip: ") + e.what());
  }
  return 0;
}
