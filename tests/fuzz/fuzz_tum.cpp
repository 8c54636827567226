// libFuzzer harness for TUM trajectories (src/io/tum.cpp): the input, written to a temp
// file, must read with rovar::ReadTum or throw rovar::DataError; a trajectory that reads
// must write with rovar::WriteTum and read back with the same number of points. Anything
// else aborts, so that libFuzzer reports it.

#include <stdlib.h>

#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <filesystem>
#include <fstream>
#include <string>

#include "rovar/error.hpp"
#include "rovar/trajectory.hpp"

namespace {

namespace fs = std::filesystem;

[[noreturn]] void Fail(const std::string& what) {
  std::fprintf(stderr, "fuzz_tum: %s\n", what.c_str());
  std::abort();
}

// A temp folder for the input and the written trajectory, removed at exit.
class TempFolder {
 public:
  TempFolder() {
    char pattern[] = "/tmp/rovar-fuzz-tum-XXXXXX";
    if (::mkdtemp(pattern) == nullptr) Fail("mkdtemp failed");
    dir_ = pattern;
  }
  ~TempFolder() {
    std::error_code ec;
    fs::remove_all(dir_, ec);
  }
  std::string Path(const char* name) const { return (dir_ / name).string(); }

 private:
  fs::path dir_;
};

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  static const TempFolder folder;
  static const std::string input_path = folder.Path("input.tum");
  static const std::string output_path = folder.Path("output.tum");
  {
    std::ofstream out(input_path, std::ios::binary | std::ios::trunc);
    out.write(reinterpret_cast<const char*>(data), static_cast<std::streamsize>(size));
    if (!out) Fail("cannot write " + input_path);
  }
  rovar::Trajectory trajectory;
  try {
    trajectory = rovar::ReadTum(input_path, "a0");
  } catch (const rovar::DataError&) {
    return 0;  // rejected input
  } catch (const std::exception& e) {
    Fail(std::string("non-DataError exception: ") + e.what());
  } catch (...) {
    Fail("unknown exception");
  }
  try {
    rovar::WriteTum(trajectory, output_path);
    const rovar::Trajectory again = rovar::ReadTum(output_path, "a0");
    if (again.points.size() != trajectory.points.size()) {
      Fail("read back " + std::to_string(again.points.size()) + " points, wrote " +
           std::to_string(trajectory.points.size()));
    }
  } catch (const std::exception& e) {
    Fail(std::string("writing and reading back failed: ") + e.what());
  }
  return 0;
}
