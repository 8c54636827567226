#include "testing/temp_dir.hpp"

#include <unistd.h>

#include <atomic>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <stdexcept>

namespace rovar::testing {

namespace fs = std::filesystem;

TempDir::TempDir() {
  static std::atomic<int> counter{0};
  const fs::path base = fs::temp_directory_path();
  for (int attempt = 0;; ++attempt) {
    fs::path candidate =
        base / ("rovar_test_" + std::to_string(::getpid()) + "_" + std::to_string(counter++));
    std::error_code ec;
    if (fs::create_directory(candidate, ec)) {
      path_ = candidate.string();
      return;
    }
    if (attempt > 1000) throw std::runtime_error("TempDir: cannot create under " + base.string());
  }
}

TempDir::~TempDir() {
  std::error_code ec;
  fs::remove_all(path_, ec);
}

std::string TempDir::File(const std::string& name) const { return path_ + "/" + name; }

void WriteFile(const std::string& path, const std::string& contents) {
  std::ofstream out(path, std::ios::binary);
  if (!out) throw std::runtime_error("WriteFile: cannot open " + path);
  out << contents;
}

std::string ReadFile(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw std::runtime_error("ReadFile: cannot open " + path);
  std::ostringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

std::string SourcePath(const std::string& relative) {
  return std::string(ROVAR_SOURCE_DIR) + "/" + relative;
}

std::string SharedDataPath(const std::string& relative) {
  return std::string(ROVAR_SHARED_DATA_DIR) + "/" + relative;
}

bool SharedDataAvailable(const std::string& relative) {
  return fs::exists(SharedDataPath(relative));
}

}  // namespace rovar::testing
