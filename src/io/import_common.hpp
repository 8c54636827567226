#pragma once
// Internal helpers of the dataset importers (include/rovar/io/importers.hpp): per-file
// bookkeeping, sort + de-duplicate, and the final assembly of a Recording (t = 0,
// agents, rates). The text table and exact parsers are in io/table.hpp.

#include <algorithm>
#include <cstdint>
#include <functional>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "io/table.hpp"
#include "rovar/error.hpp"
#include "rovar/io/importers.hpp"
#include "rovar/recording.hpp"

namespace rovar::io::import {

// The text table and exact parsers of io/table.hpp, as the importers knew them.
using io::ParseDateTimeNs;
using io::ParseDecimalInteger;
using io::Row;
using io::Table;

// ---- file and key names -------------------------------------------------------------

// The number in a name of the form PREFIX<digits>SUFFIX, with min_digits..max_digits
// digits (and no leading zero when no_leading_zero); nullopt for any other name.
// E.g. NumberedName("anchor_12.csv", "anchor_", ".csv", 1, 9) == 12.
std::optional<int> NumberedName(std::string_view name,
                                std::string_view prefix,
                                std::string_view suffix,
                                int min_digits,
                                int max_digits,
                                bool no_leading_zero = false);

// ---- bookkeeping --------------------------------------------------------------------

// Counts of one source file, written into the ImportReport.
class FileLog {
 public:
  FileLog(ImportReport* report, const std::string& name) : file_(&report->files[name]) {}
  void Read() { ++file_->rows_read; }
  void Skip(const std::string& reason, int count = 1) {
    if (count > 0) file_->skipped[reason] += count;
  }
  void Adjust(const std::string& reason) { ++file_->adjusted[reason]; }
  void SetKept(int kept) { file_->kept = kept; }

 private:
  ImportFileReport* file_;
};

extern const char* const kReasonDuplicate;    // exactly equal to an earlier row
extern const char* const kReasonRepeatedKey;  // same key, other values (first kept)
extern const char* const kReasonNonPositive;  // range <= 0: no measurement
extern const char* const kReasonTooLong;      // range > max_range_m

// Sorts *items by key (stable) and removes later items whose key equals an earlier
// one: counted as duplicates when `same` says the values are equal too, else as
// repeated keys. `key` returns something comparable with < and ==.
template <typename T, typename Key, typename Same>
void SortAndDedupe(std::vector<T>* items, Key key, Same same, FileLog* log) {
  const auto less = [&](const T& a, const T& b) { return key(a) < key(b); };
  if (!std::is_sorted(items->begin(), items->end(), less)) {
    std::stable_sort(items->begin(), items->end(), less);
  }
  size_t kept = 0;  // in place: items [0, kept) are the unique ones so far
  for (size_t i = 0; i < items->size(); ++i) {
    T& item = (*items)[i];
    if (kept > 0 && key((*items)[kept - 1]) == key(item)) {
      log->Skip(same((*items)[kept - 1], item) ? kReasonDuplicate : kReasonRepeatedKey);
      continue;
    }
    if (kept != i) (*items)[kept] = std::move(item);
    ++kept;
  }
  items->erase(items->begin() + kept, items->end());
}

// The median absolute deviation from the median (of a fit's residuals); 0 when empty.
double MedianAbsoluteDeviation(std::vector<double> values);

// Skips (and counts) a range that is not a measurement or is over the limit; true when
// the range is usable.
bool AcceptRange(double range_m, const ImportOptions& options, FileLog* log);

// The earliest time seen, over every parsed UWB and GT row (skipped ones included, so
// t = 0 does not depend on the filters).
class Earliest {
 public:
  void See(int64_t t_ns) {
    if (!seen_ || t_ns < t_ns_) t_ns_ = t_ns;
    seen_ = true;
  }
  bool seen() const { return seen_; }
  int64_t t_ns() const { return t_ns_; }

 private:
  bool seen_ = false;
  int64_t t_ns_ = 0;
};

// The start of every importer: validates the options (DataError "ImportOptions: ..."),
// and returns the report to fill: `report`, or `local` when it is null, reset, with its
// kind set.
ImportReport* BeginImport(const ImportOptions& options,
                          const std::string& kind,
                          ImportReport* report,
                          ImportReport* local);

// Shifts every uwb, gt, vo and imu time by -origin_ns (which must be <= all of them), fills
// meta.agents (in the given order), uwb_rate_hz (ranges per agent and anchor per
// second of that agent's UWB span, mean over agents), gt_rate_hz (samples per second
// of each agent's GT span, mean) and, when there is VO, vo_rate_hz (likewise), rounded
// to 0.01 Hz, and report->origin_ns.
// The streams must already be sorted and de-duplicated.
void FinishRecording(const std::vector<std::string>& agents,
                     int64_t origin_ns,
                     Recording* recording,
                     ImportReport* report);

// Path join and a readable "A, B, C" list.
std::string JoinPath(const std::string& dir, const std::string& name);
std::string JoinList(const std::vector<std::string>& items);
// The last n components of the absolute, normalised path ("LOS/Trajectory_A/Case_1").
std::string PathTail(const std::string& dir, int n);

// Throws DataError(path, "missing file ...") unless `path` is a regular file.
void RequireFile(const std::string& path, const std::string& what);
// Throws DataError unless `path` is a folder.
void RequireDir(const std::string& path, const std::string& what);

}  // namespace rovar::io::import
