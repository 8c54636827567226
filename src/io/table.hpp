#pragma once
// Reading external datasets' text tables (src/io internal; also used by the simulator's
// calibration and the RF benchmarks): a comma-separated table with line/column errors
// (header optional, looked up by name), and exact parsers for date-time strings and
// float-written integers.

#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "rovar/error.hpp"
#include "rovar/types.hpp"

namespace rovar::io {

// ---- exact parsers (false + *error on failure; the caller adds the location) ---------

// "YYYY-MM-DD H[H]:MM:SS[.F]" (one space or 'T' between date and time, 1..9 fraction
// digits) as a naive wall-clock time: ns since 1970-01-01 00:00:00 of the same clock,
// no timezone or DST applied. Fields are range-checked (month, day of month, 0..23,
// 0..59, 0..59).
bool ParseDateTimeNs(std::string_view text, int64_t* t_ns, std::string* error);

// An integer written as a decimal, maybe with an exponent ("1.7345014855003267e+18"),
// converted exactly from its digits (rounded half up to an integer), no double involved.
bool ParseDecimalInteger(std::string_view text, int64_t* value, std::string* error);

// ---- text table ---------------------------------------------------------------------

class Table;

// One data line: fields split at ',', ASCII spaces/tabs trimmed; a field in double
// quotes (no escapes inside) has its quotes removed.
class Row {
 public:
  int line() const { return line_; }
  int size() const { return static_cast<int>(fields_.size()); }
  std::string_view Raw(int column) const { return fields_.at(column); }
  bool Empty(int column) const { return fields_.at(column).empty(); }
  // The whole line (for exact-duplicate checks).
  std::string_view Text() const { return text_; }

  // Throws unless the row has exactly `count` fields.
  void CheckColumnCount(int count) const;
  double Double(int column) const;  // finite
  // The field as a finite number; nullopt when missing, empty or not a finite number
  // (for readers that skip and count bad rows).
  std::optional<double> TryDouble(int column) const;
  int64_t Integer(int column) const;
  int64_t DateTimeNs(int column) const;
  // Decimal seconds as ns, exactly from the digits (an exponent allowed, digits beyond ns
  // rounded half up).
  int64_t SecondsNs(int column) const;
  int64_t DecimalIntegerNs(int column) const;

  // An error at this row and 0-based column (-1: the whole row), named after the
  // table's header when it has one.
  DataError Error(int column, const std::string& message) const;

 private:
  friend class Table;
  const Table* table_ = nullptr;
  int line_ = 0;
  std::string_view text_;
  std::vector<std::string_view> fields_;
};

struct TableOptions {
  // false: an empty line inside the file is a row (and fails its column-count check);
  // true: empty lines are skipped. Empty lines at the end are never rows.
  bool skip_empty_lines = false;
  // true: fields are separated by runs of spaces/tabs instead of ',' (no quoting, no
  // empty fields; leading and trailing blanks ignored), e.g. libRSF's text files.
  bool whitespace_separated = false;
};

// A comma-separated text table of an external dataset, read whole into memory: an
// optional header, then rows. Errors name the file, line and column (by header name).
// (Our own recording files have the stricter io::CsvFile of csv.hpp.)
class Table {
 public:
  // Reads `path`; throws DataError when it is missing or unreadable. `name` is the
  // file's label in messages (e.g. its path relative to the run folder).
  Table(const std::string& path, std::string name, TableOptions options = {});
  explicit Table(const std::string& path) : Table(path, path) {}

  // Reads line 1 and checks it equals `columns` exactly (after trimming); throws a
  // DataError naming file, line 1 and the first column that differs.
  void ExpectHeader(const std::vector<std::string>& columns);
  // Reads line 1 as the header, whatever its columns (then look them up by name).
  // Throws DataError for an empty file or a repeated column name.
  void ReadHeader();
  bool Has(const std::string& column) const;
  // The 0-based index of a header column; throws DataError naming the file when absent.
  int Column(const std::string& column) const;
  // Next data line; false at the end. An unterminated quote throws DataError.
  bool Next(Row* row);

  const std::string& path() const { return path_; }
  const std::string& name() const { return name_; }
  // Number of lines in the file (for reserving).
  size_t LineCount() const;
  const std::vector<std::string>& header() const { return header_; }

 private:
  std::string path_;
  std::string name_;
  TableOptions options_;
  std::string text_;
  std::vector<std::string> header_;
  size_t pos_ = 0;
  int line_ = 0;
};

}  // namespace rovar::io
