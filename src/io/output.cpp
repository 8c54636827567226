#include "rovar/io/output.hpp"

#include <fcntl.h>
#include <fnmatch.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <system_error>

#include "rovar/error.hpp"

namespace rovar::io {
namespace {

namespace fs = std::filesystem;

std::string Errno() { return std::strerror(errno); }

// Whether everything in `dir` (no deeper folders) is one of `own`'s files.
bool HoldsOnlyOwnFiles(const fs::path& dir, const OutputFiles& own) {
  std::error_code ec;
  for (const fs::directory_entry& entry : fs::directory_iterator(dir, ec)) {
    if (entry.is_symlink(ec) || entry.is_directory(ec) ||
        !own.Matches(entry.path().filename().string(), false)) {
      return false;
    }
  }
  return !ec;
}

}  // namespace

void WriteFileAtomically(const std::string& path, const std::string& contents) {
  const std::string temp = path + ".tmp-" + std::to_string(::getpid());
  const int fd = ::open(temp.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_NOFOLLOW | O_CLOEXEC, 0644);
  if (fd < 0) throw DataError(path, 0, 0, "", "cannot open for writing: " + Errno());
  size_t written = 0;
  while (written < contents.size()) {
    const ssize_t n = ::write(fd, contents.data() + written, contents.size() - written);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) {
      const std::string why = Errno();
      ::close(fd);
      ::unlink(temp.c_str());
      throw DataError(path, 0, 0, "", "write failed: " + why);
    }
    written += static_cast<size_t>(n);
  }
  if (::close(fd) != 0 || std::rename(temp.c_str(), path.c_str()) != 0) {
    const std::string why = Errno();
    ::unlink(temp.c_str());
    throw DataError(path, 0, 0, "", "write failed: " + why);
  }
}

bool OutputFiles::Matches(const std::string& name, bool is_directory) const {
  for (const std::string& pattern : patterns) {
    const bool folder_pattern = !pattern.empty() && pattern.back() == '/';
    if (folder_pattern != is_directory) continue;
    const std::string glob = folder_pattern ? pattern.substr(0, pattern.size() - 1) : pattern;
    if (::fnmatch(glob.c_str(), name.c_str(), FNM_PERIOD) == 0) {
      return true;
    }
  }
  return false;
}

OutputFiles RecordingOutputFiles() {
  return {{"meta.yaml", "anchors.csv", "uwb.csv", "vo.csv", "imu.csv", "inter_agent_uwb.csv",
           "gt.csv", "uwb_truth.csv", "*.tmp-*"}};
}

OutputFiles TrajectoryOutputFiles() { return {{"*.tum"}}; }

void PrepareOutputFolder(const std::string& dir, bool force, const OutputFiles& own) {
  std::error_code ec;
  const fs::file_status status = fs::status(dir, ec);
  if (ec && ec != std::errc::no_such_file_or_directory) {
    throw DataError(dir, 0, 0, "", "cannot access the output folder: " + ec.message());
  }
  if (!fs::exists(status)) {
    fs::create_directories(dir, ec);
    if (ec) throw DataError(dir, 0, 0, "", "cannot create the output folder: " + ec.message());
    return;
  }
  if (!fs::is_directory(status)) throw DataError(dir, 0, 0, "", "the output path is not a folder");
  std::vector<fs::directory_entry> entries;
  for (const fs::directory_entry& entry : fs::directory_iterator(dir, ec)) entries.push_back(entry);
  if (ec) throw DataError(dir, 0, 0, "", "cannot list the output folder: " + ec.message());
  if (entries.empty()) return;
  if (!force) {
    throw DataError(dir, 0, 0, "",
                    "the output folder is not empty (" + std::to_string(entries.size()) +
                        " entries); give a new folder, or --force to replace rovar's own files "
                        "there (nothing else is touched)");
  }
  for (const fs::directory_entry& entry : entries) {
    const std::string name = entry.path().filename().string();
    const bool link = entry.is_symlink(ec);
    const bool folder = !link && entry.is_directory(ec);
    if (folder) {
      if (own.Matches(name, true) && HoldsOnlyOwnFiles(entry.path(), own)) {
        fs::remove_all(entry.path(), ec);
      }
    } else if (own.Matches(name, false) || (link && own.Matches(name, true))) {
      fs::remove(entry.path(), ec);  // a link itself, never what it points to
    }
    if (ec) throw DataError(entry.path().string(), 0, 0, "", "cannot remove: " + ec.message());
  }
}

void PrepareOutputSubfolder(const std::string& dir) {
  std::error_code ec;
  const fs::file_status status = fs::symlink_status(dir, ec);
  if (fs::is_symlink(status)) {
    throw DataError(dir, 0, 0, "", "is a symlink; rovar does not write through links");
  }
  if (fs::exists(status) && !fs::is_directory(status)) {
    throw DataError(dir, 0, 0, "", "exists and is not a folder");
  }
  fs::create_directories(dir, ec);
  if (ec) throw DataError(dir, 0, 0, "", "cannot create the folder: " + ec.message());
}

}  // namespace rovar::io
