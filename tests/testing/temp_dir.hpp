#pragma once
// Test helpers: a scratch folder removed at scope exit, file writing, and the paths of
// the source tree and of the shared real data.

#include <string>

namespace rovar::testing {

// A fresh empty folder under the system temp dir, removed (recursively) on destruction.
class TempDir {
 public:
  TempDir();
  ~TempDir();
  TempDir(const TempDir&) = delete;
  TempDir& operator=(const TempDir&) = delete;

  const std::string& path() const { return path_; }
  // path() + "/" + name
  std::string File(const std::string& name) const;

 private:
  std::string path_;
};

void WriteFile(const std::string& path, const std::string& contents);
std::string ReadFile(const std::string& path);

// Absolute path of a file in the source tree, e.g. SourcePath("config/sim/uwb_model.yaml").
std::string SourcePath(const std::string& relative);
// Absolute path into ../shared/data; SharedDataAvailable tells whether it exists.
std::string SharedDataPath(const std::string& relative);
bool SharedDataAvailable(const std::string& relative);

}  // namespace rovar::testing
