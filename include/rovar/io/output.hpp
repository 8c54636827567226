#pragma once
// Safe outputs: every file rovar writes goes to a temporary name in its folder and is
// renamed into place, so a reader sees the old file or the whole new one, never a cut one
// (a kill -9 leaves at most a "NAME.tmp-PID" file beside it); the rename replaces a
// symlink at NAME instead of writing through it. An output folder is new or empty unless
// the user says --force, which clears rovar's own files there and nothing else; a link in
// it is never followed out.

#include <string>
#include <vector>

namespace rovar::io {

// Writes `contents` to `path` through "path.tmp-PID" and a rename. Throws DataError
// naming the path when it cannot.
void WriteFileAtomically(const std::string& path, const std::string& contents);

// What a verb writes into its output folder: file names and shell patterns (fnmatch:
// "*.tum"), and sub-folders ("NAME/" or "*/") holding the same kinds of files.
struct OutputFiles {
  std::vector<std::string> patterns;

  bool Matches(const std::string& name, bool is_directory) const;
};

// The recording files (WriteRecording) and the trajectory files (WriteTrajectories).
OutputFiles RecordingOutputFiles();
OutputFiles TrajectoryOutputFiles();

// Makes `dir` ready for a verb's outputs: creates it when missing; a non-empty folder is
// refused (DataError naming it and --force) unless `force`, which removes the entries
// `own` matches (a matching sub-folder only when everything in it matches too) and
// keeps everything else. A symlink where a file or sub-folder is to be written is
// removed with --force (the link, never its target), else refused.
void PrepareOutputFolder(const std::string& dir, bool force, const OutputFiles& own);

// A sub-folder of an output folder for writing (e.g. compare's OUT/TRACKER): created when
// missing; refused when it is a symlink or not a folder.
void PrepareOutputSubfolder(const std::string& dir);

}  // namespace rovar::io
