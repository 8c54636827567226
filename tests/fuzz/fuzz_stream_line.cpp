// libFuzzer harness for the `rovar stream` line parser (src/io/stream_line.cpp):
// rovar::io::ParseStreamLine on any line the CLI can pass (not empty, not a '#' comment, no
// '\n') must not throw or crash, and a rejection must name a 1-based column and say why.
// Anything else aborts, so that libFuzzer reports it.

#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <string>
#include <string_view>

#include "rovar/io/stream_line.hpp"

namespace {

[[noreturn]] void Fail(const std::string& what) {
  std::fprintf(stderr, "fuzz_stream_line: %s\n", what.c_str());
  std::abort();
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string_view line(reinterpret_cast<const char*>(data), size);
  if (line.empty() || line.front() == '#' || line.find('\n') != std::string_view::npos) return 0;
  rovar::io::StreamMeasurement m;
  rovar::io::StreamLineError error;
  try {
    if (!rovar::io::ParseStreamLine(line, &m, &error)) {
      if (error.column < 1 || error.message.empty()) {
        Fail("rejection without a column or a message (column " + std::to_string(error.column) +
             ", field '" + error.field + "')");
      }
    }
  } catch (const std::exception& e) {
    Fail(std::string("ParseStreamLine threw: ") + e.what());
  } catch (...) {
    Fail("ParseStreamLine threw an unknown exception");
  }
  return 0;
}
