#pragma once
// Internal CSV tokenizer and typed field parsers for the recording readers (src/io/).
//
// A CSV file here is: an optional UTF-8 BOM, a header line with the exact expected
// column names, then one row per line. Fields are separated by ',' with no quoting;
// ASCII spaces and tabs around a field are trimmed. Lines may end in LF or CRLF; a
// missing final newline is fine, and empty lines at the very end of the file are
// ignored. An empty line anywhere else is a row with the wrong column count.
//
// Errors are rovar::DataError "FILE:LINE:COLUMN (FIELD): MESSAGE" where LINE is the
// 1-based line in the file and COLUMN the 1-based field index in the row.
//
// Number formats (all locale-independent):
//   integer  [+|-]DIGITS                      (std::from_chars)
//   double   [+|-]DIGITS[.DIGITS][e[+|-]DIGITS], finite only (NaN/Inf rejected)
//   time     seconds as [+]DIGITS[.DIGITS] with at most 9 decimals, >= 0, converted
//            exactly to int64 nanoseconds (no floating point involved).

#include <cstdint>
#include <istream>
#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "rovar/error.hpp"

namespace rovar::io {

// ---- number parsing (no location; the caller adds it) ---------------------------

// Parses seconds into nanoseconds exactly. With `lenient`, an exponent is accepted and
// digits beyond nanoseconds are rounded half up (for external files such as TUM);
// otherwise more than 9 decimals is an error. Returns false and sets *error on failure.
bool ParseSecondsToNs(std::string_view text, bool lenient, int64_t* t_ns, std::string* error);
bool ParseFiniteDouble(std::string_view text, double* value, std::string* error);
bool ParseInt64(std::string_view text, int64_t* value, std::string* error);

// ---- formatting (byte-deterministic, locale-independent) ------------------------

// "VALUE outside [LO, HI] (WHAT)" for a bound violation, numbers in %g.
std::string OutsideBounds(double value, double lo, double hi);

// "S.NNNNNNNNN": seconds with exactly 9 decimals, by integer arithmetic.
std::string FormatSecondsNs(int64_t t_ns);
// snprintf("%.*f"); a result that rounds to zero is written without a minus sign.
std::string FormatFixed(double value, int decimals);

// True for a usable agent/anchor id: 1..64 characters from [A-Za-z0-9_.:-], not "."
// or ".." (ids become file names, e.g. DIR/<agent>.tum).
bool IsValidId(std::string_view id);

// Trims ASCII spaces and tabs at both ends.
std::string_view Trim(std::string_view text);

// `text` in single quotes for an error message: at most 40 characters, non-printable
// bytes as \xNN.
std::string QuoteForError(std::string_view text);
// The same without the quotes (printable text comes back as it is).
std::string Escaped(std::string_view text);

// Splits a line of a whitespace table (TUM, KITTI, keypoint files) into fields at runs
// of spaces/tabs and at single commas. Returns false (and the 0-based index of the bad
// field in *bad_field) for an empty comma field.
bool SplitSpaceFields(std::string_view line, std::vector<std::string_view>* fields, int* bad_field);

// Reads a whole file into *contents; false if it cannot be opened or read.
bool ReadWholeFile(const std::string& path, std::string* contents);
// Writes a file atomically (rovar/io/output.hpp); throws DataError naming the path.
void WriteWholeFile(const std::string& path, const std::string& contents);

// ---- rows ------------------------------------------------------------------------

class CsvRow {
 public:
  const std::string& file() const { return *file_; }
  int line() const { return line_; }
  int size() const { return static_cast<int>(fields_.size()); }
  std::string_view Raw(int column) const;

  // Throws unless the row has exactly as many fields as the header.
  void CheckColumnCount() const;

  // Typed accessors; `column` is 0-based, errors report it 1-based with its name.
  int64_t TimeNs(int column) const;
  double Double(int column) const;
  std::optional<double> OptionalDouble(int column) const;
  // A finite number in [lo, hi] (rovar/limits.hpp's physical bounds).
  double Bounded(int column, double lo, double hi) const;
  std::optional<double> OptionalBounded(int column, double lo, double hi) const;
  // Bounded by +-limits::kMaxCoordinateM.
  double Coordinate(int column) const;
  int64_t Integer(int column) const;
  int NonNegativeInt(int column) const;
  std::string Id(int column) const;

  // An error located at this row and column (0-based; -1 for the whole row).
  DataError Error(int column, const std::string& message) const;

 private:
  friend class CsvFile;
  const std::string* file_ = nullptr;
  const std::vector<std::string>* header_ = nullptr;
  int line_ = 0;
  std::vector<std::string_view> fields_;
};

// A text file read line by line (never whole: memory stays at one line), at most
// max_bytes a line. Lines come without their newline and a CR before it; a UTF-8 BOM on
// line 1 is dropped.
class LineReader {
 public:
  static constexpr size_t kMaxLineBytes = 1 << 20;

  // Owns `in`; `file` names it in errors.
  LineReader(std::unique_ptr<std::istream> in, std::string file);
  // Reads `in` without owning it (e.g. std::cin), at most max_bytes a line.
  LineReader(std::istream& in, std::string file, size_t max_bytes);

  // The next line; false at the end. A longer line than max_bytes is a DataError naming
  // it (not a file of ours), or with `overlong` given is read to its end, cut to
  // max_bytes, and *overlong set.
  bool Next(std::string* line, bool* overlong = nullptr);
  int line_number() const { return line_number_; }  // of the last line read
  const std::string& file() const { return file_; }

 private:
  std::unique_ptr<std::istream> owned_;
  std::istream* in_ = nullptr;
  std::string file_;
  size_t max_bytes_ = kMaxLineBytes;
  int line_number_ = 0;
};

// Opens `path` for a LineReader; throws DataError when the file cannot be read.
LineReader OpenLines(const std::string& path);

// A CSV file read through a LineReader, so a file of any size is checked as it is read
// and a non-CSV file fails at its first line.
class CsvFile {
 public:
  // Takes the file's text; `file` names it in errors.
  CsvFile(std::string text, std::string file);
  explicit CsvFile(LineReader lines);

  // Reads line 1 and checks it equals one of `candidates` (column names in order).
  // Returns the index of the matching candidate; throws DataError naming the file,
  // line 1, the expected header and what differs (missing/extra/renamed column).
  int ExpectHeader(const std::vector<std::vector<std::string>>& candidates);

  // Advances to the next data line; false at the end. Call ExpectHeader first. The row's
  // fields stay valid until the next call.
  bool Next(CsvRow* row);

  const std::string& file() const { return lines_.file(); }

 private:
  LineReader lines_;
  std::vector<std::string> header_;
  std::string line_;  // the current line
  std::string held_;  // a line read ahead past empty lines
  int held_line_number_ = 0;
  int pending_empty_ = 0;  // empty lines before held_ still to be returned as rows
  bool has_held_ = false;
};

// Reads `path` into a CsvFile; throws DataError when the file cannot be read.
CsvFile OpenCsv(const std::string& path);

}  // namespace rovar::io
