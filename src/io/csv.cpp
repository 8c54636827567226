#include "io/csv.hpp"

#include <algorithm>
#include <charconv>
#include <cinttypes>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <limits>
#include <sstream>
#include <utility>

#include "rovar/io/output.hpp"
#include "rovar/limits.hpp"

namespace rovar::io {
namespace {

bool IsDigit(char c) { return c >= '0' && c <= '9'; }

std::string Join(const std::vector<std::string>& names) {
  std::string out;
  for (size_t i = 0; i < names.size(); ++i) out += (i ? "," : "") + names[i];
  return out;
}

std::string JoinEscaped(const std::vector<std::string>& names) {
  std::string out;
  for (size_t i = 0; i < names.size(); ++i) out += (i ? "," : "") + Escaped(names[i]);
  return out;
}

// Describes how `got` differs from `expected`: missing, extra or renamed columns.
std::string DescribeHeaderDiff(const std::vector<std::string>& got,
                               const std::vector<std::string>& expected) {
  std::vector<std::string> missing, extra;
  for (const auto& name : expected) {
    if (std::find(got.begin(), got.end(), name) == got.end()) missing.push_back(name);
  }
  for (const auto& name : got) {
    if (std::find(expected.begin(), expected.end(), name) == expected.end()) {
      extra.push_back(name);
    }
  }
  std::string out;
  if (missing.size() == 1 && extra.size() == 1) {
    return "column '" + Escaped(extra[0]) + "' should be '" + missing[0] + "'";
  }
  if (!missing.empty()) out += "missing column(s) " + Join(missing);
  if (!extra.empty())
    out += std::string(out.empty() ? "" : "; ") + "unexpected column(s) " + JoinEscaped(extra);
  if (out.empty())
    out = got.size() == expected.size() ? "columns out of order" : "duplicate columns";
  return out;
}

}  // namespace

// ---- number parsing ---------------------------------------------------------------

bool ParseSecondsToNs(std::string_view text, bool lenient, int64_t* t_ns, std::string* error) {
  size_t i = 0;
  if (i < text.size() && text[i] == '+') ++i;
  if (i < text.size() && text[i] == '-') {
    *error = "time must be >= 0, got " + QuoteForError(text);
    return false;
  }
  std::string digits;  // integer and fraction digits, without the point
  size_t int_digits = 0;
  while (i < text.size() && IsDigit(text[i])) digits += text[i++], ++int_digits;
  size_t frac_digits = 0;
  if (i < text.size() && text[i] == '.') {
    ++i;
    while (i < text.size() && IsDigit(text[i])) digits += text[i++], ++frac_digits;
  }
  int exponent = 0;
  if (lenient && !digits.empty() && i < text.size() && (text[i] == 'e' || text[i] == 'E')) {
    ++i;
    const bool negative = i < text.size() && text[i] == '-';
    if (i < text.size() && (text[i] == '+' || text[i] == '-')) ++i;
    const size_t first = i;
    while (i < text.size() && IsDigit(text[i]) && exponent < 1000) {
      exponent = exponent * 10 + (text[i++] - '0');
    }
    if (i == first) digits.clear();  // "1e" or "1e+": malformed
    if (negative) exponent = -exponent;
  }
  if (digits.empty() || i != text.size()) {
    *error = std::string("expected a time in seconds (") +
             (lenient ? "decimal" : "digits with at most 9 decimals") + "), got " +
             QuoteForError(text);
    return false;
  }
  if (!lenient && frac_digits > 9) {
    *error = "time has more than 9 decimals (nanosecond resolution): " + QuoteForError(text);
    return false;
  }
  // Position of the decimal point within `digits` after applying the exponent.
  const long point = static_cast<long>(int_digits) + exponent;
  auto digit_at = [&](long k) -> int {
    return (k >= 0 && k < static_cast<long>(digits.size())) ? digits[k] - '0' : 0;
  };
  constexpr int64_t kMaxSeconds = std::numeric_limits<int64_t>::max() / 1'000'000'000 - 1;
  int64_t seconds = 0;
  for (long k = 0; k < point; ++k) {
    seconds = seconds * 10 + digit_at(k);
    if (seconds > kMaxSeconds) {
      *error = "time out of range: " + QuoteForError(text);
      return false;
    }
  }
  int64_t ns = 0;
  for (long k = point; k < point + 9; ++k) ns = ns * 10 + digit_at(k);
  if (digit_at(point + 9) >= 5) ++ns;  // only lenient input can have this digit
  *t_ns = seconds * 1'000'000'000 + ns;
  return true;
}

bool ParseFiniteDouble(std::string_view text, double* value, std::string* error) {
  std::string_view body = text;
  const bool plus = !body.empty() && body[0] == '+';
  if (plus) body.remove_prefix(1);
  double parsed = 0.0;
  const char* end = body.data() + body.size();
  const auto result = std::from_chars(body.data(), end, parsed, std::chars_format::general);
  if (body.empty() || (plus && (body[0] == '+' || body[0] == '-')) ||
      result.ec == std::errc::invalid_argument || result.ptr != end) {
    *error = "expected a number, got " + QuoteForError(text);
    return false;
  }
  if (result.ec == std::errc::result_out_of_range || !std::isfinite(parsed)) {
    *error = "expected a finite number, got " + QuoteForError(text);
    return false;
  }
  *value = parsed;
  return true;
}

bool ParseInt64(std::string_view text, int64_t* value, std::string* error) {
  std::string_view body = text;
  const bool plus = !body.empty() && body[0] == '+';
  if (plus) body.remove_prefix(1);
  int64_t parsed = 0;
  const char* end = body.data() + body.size();
  const auto result = std::from_chars(body.data(), end, parsed);
  if (body.empty() || (plus && (body[0] == '+' || body[0] == '-')) || result.ec != std::errc() ||
      result.ptr != end) {
    *error = "expected an integer, got " + QuoteForError(text);
    return false;
  }
  *value = parsed;
  return true;
}

// ---- formatting -------------------------------------------------------------------

std::string FormatSecondsNs(int64_t t_ns) {
  const bool negative = t_ns < 0;
  // Work in unsigned to cover INT64_MIN.
  const uint64_t magnitude =
      negative ? static_cast<uint64_t>(-(t_ns + 1)) + 1 : static_cast<uint64_t>(t_ns);
  char buf[40];
  std::snprintf(buf, sizeof(buf), "%s%" PRIu64 ".%09" PRIu64, negative ? "-" : "",
                magnitude / 1'000'000'000u, magnitude % 1'000'000'000u);
  return buf;
}

std::string OutsideBounds(double value, double lo, double hi) {
  char buf[160];
  std::snprintf(buf, sizeof(buf), "%g outside [%g, %g] (the physical bounds, rovar/limits.hpp)",
                value, lo, hi);
  return buf;
}

std::string FormatFixed(double value, int decimals) {
  // Any finite double: %.*f of 1e308 is 309 digits and the decimals, so size it first.
  const int size = std::snprintf(nullptr, 0, "%.*f", decimals, value);
  std::string out(static_cast<size_t>(std::max(size, 0)) + 1, '\0');
  std::snprintf(out.data(), out.size(), "%.*f", decimals, value);
  out.resize(static_cast<size_t>(std::max(size, 0)));
  if (!out.empty() && out[0] == '-' && out.find_first_not_of("-0.") == std::string::npos)
    out.erase(0, 1);
  return out;
}

bool IsValidId(std::string_view id) {
  if (id.empty() || id.size() > 64 || id == "." || id == "..") return false;
  for (char c : id) {
    const bool ok = (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || IsDigit(c) || c == '_' ||
                    c == '-' || c == '.' || c == ':';
    if (!ok) return false;
  }
  return true;
}

std::string QuoteForError(std::string_view text) { return "'" + Escaped(text) + "'"; }

std::string Escaped(std::string_view text) {
  constexpr size_t kMaxShown = 40;
  std::string out;
  for (size_t i = 0; i < text.size() && i < kMaxShown; ++i) {
    const unsigned char c = static_cast<unsigned char>(text[i]);
    if (c >= 0x20 && c < 0x7f) {
      out += static_cast<char>(c);
    } else {
      char buf[8];
      std::snprintf(buf, sizeof(buf), "\\x%02x", c);
      out += buf;
    }
  }
  if (text.size() > kMaxShown) out += "...";
  return out;
}

std::string_view Trim(std::string_view text) {
  while (!text.empty() && (text.front() == ' ' || text.front() == '\t')) text.remove_prefix(1);
  while (!text.empty() && (text.back() == ' ' || text.back() == '\t')) text.remove_suffix(1);
  return text;
}

bool ReadWholeFile(const std::string& path, std::string* contents) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return false;
  contents->clear();
  char buffer[1 << 16];
  while (in.read(buffer, sizeof(buffer)) || in.gcount() > 0) contents->append(buffer, in.gcount());
  return !in.bad();
}

void WriteWholeFile(const std::string& path, const std::string& contents) {
  WriteFileAtomically(path, contents);
}

// ---- rows -------------------------------------------------------------------------

std::string_view CsvRow::Raw(int column) const { return fields_.at(column); }

DataError CsvRow::Error(int column, const std::string& message) const {
  if (column < 0) return DataError(*file_, line_, 0, "", message);
  const std::string name =
      column < static_cast<int>(header_->size()) ? (*header_)[column] : std::string();
  return DataError(*file_, line_, column + 1, name, message);
}

void CsvRow::CheckColumnCount() const {
  if (fields_.size() == header_->size()) return;
  throw Error(-1, "expected " + std::to_string(header_->size()) + " columns (" + Join(*header_) +
                      "), got " + std::to_string(fields_.size()));
}

int64_t CsvRow::TimeNs(int column) const {
  int64_t t_ns = 0;
  std::string error;
  if (Raw(column).empty()) throw Error(column, "empty field, expected a time in seconds");
  if (!ParseSecondsToNs(Raw(column), false, &t_ns, &error)) throw Error(column, error);
  return t_ns;
}

double CsvRow::Double(int column) const {
  if (Raw(column).empty()) throw Error(column, "empty field, expected a finite number");
  double value = 0.0;
  std::string error;
  if (!ParseFiniteDouble(Raw(column), &value, &error)) throw Error(column, error);
  return value;
}

std::optional<double> CsvRow::OptionalDouble(int column) const {
  if (Raw(column).empty()) return std::nullopt;
  return Double(column);
}

double CsvRow::Bounded(int column, double lo, double hi) const {
  const double value = Double(column);
  if (value < lo || value > hi) throw Error(column, OutsideBounds(value, lo, hi));
  return value;
}

std::optional<double> CsvRow::OptionalBounded(int column, double lo, double hi) const {
  if (Raw(column).empty()) return std::nullopt;
  return Bounded(column, lo, hi);
}

double CsvRow::Coordinate(int column) const {
  return Bounded(column, -limits::kMaxCoordinateM, limits::kMaxCoordinateM);
}

int64_t CsvRow::Integer(int column) const {
  if (Raw(column).empty()) throw Error(column, "empty field, expected an integer");
  int64_t value = 0;
  std::string error;
  if (!ParseInt64(Raw(column), &value, &error)) throw Error(column, error);
  return value;
}

int CsvRow::NonNegativeInt(int column) const {
  int64_t value = 0;
  std::string error;
  if (Raw(column).empty() || !ParseInt64(Raw(column), &value, &error) || value < 0 ||
      value > std::numeric_limits<int>::max()) {
    throw Error(column, "expected a non-negative integer, got " + QuoteForError(Raw(column)));
  }
  return static_cast<int>(value);
}

std::string CsvRow::Id(int column) const {
  if (!IsValidId(Raw(column))) {
    throw Error(column, "expected an id (1-64 characters of A-Z a-z 0-9 _ - . :), got " +
                            QuoteForError(Raw(column)));
  }
  return std::string(Raw(column));
}

// ---- file -------------------------------------------------------------------------

LineReader::LineReader(std::unique_ptr<std::istream> in, std::string file)
    : owned_(std::move(in)), in_(owned_.get()), file_(std::move(file)) {}

LineReader::LineReader(std::istream& in, std::string file, size_t max_bytes)
    : in_(&in), file_(std::move(file)), max_bytes_(max_bytes) {}

bool LineReader::Next(std::string* line, bool* overlong) {
  line->clear();
  if (overlong) *overlong = false;
  std::streambuf* buffer = in_->rdbuf();
  bool any = false;
  for (int c = buffer->sbumpc(); c != std::char_traits<char>::eof(); c = buffer->sbumpc()) {
    any = true;
    if (c == '\n') break;
    if (line->size() < max_bytes_) {
      line->push_back(static_cast<char>(c));
    } else if (overlong) {
      *overlong = true;
    } else {
      throw DataError(
          file_, line_number_ + 1, 0, "",
          "line longer than " + std::to_string(max_bytes_) + " bytes (not a file of this format)");
    }
  }
  if (!any) return false;
  ++line_number_;
  if (line_number_ == 1 && line->compare(0, 3, "\xEF\xBB\xBF") == 0) line->erase(0, 3);
  if (!line->empty() && line->back() == '\r') line->pop_back();
  return true;
}

LineReader OpenLines(const std::string& path) {
  auto in = std::make_unique<std::ifstream>(path, std::ios::binary);
  if (!*in) throw DataError(path, 0, 0, "", "cannot read file");
  return LineReader(std::move(in), path);
}

CsvFile::CsvFile(std::string text, std::string file)
    : CsvFile(LineReader(std::make_unique<std::istringstream>(std::move(text)), std::move(file))) {}

CsvFile::CsvFile(LineReader lines) : lines_(std::move(lines)) {}

int CsvFile::ExpectHeader(const std::vector<std::vector<std::string>>& candidates) {
  std::string expected_text;
  for (size_t i = 0; i < candidates.size(); ++i) {
    expected_text += (i ? "' or '" : "'") + Join(candidates[i]);
  }
  expected_text += "'";
  if (!lines_.Next(&line_)) {
    throw DataError(file(), 1, 0, "", "empty file, expected header " + expected_text);
  }
  const std::string_view line = line_;
  std::vector<std::string> got;
  size_t start = 0;
  while (true) {
    const size_t comma = line.find(',', start);
    got.emplace_back(
        Trim(line.substr(start, comma == std::string_view::npos ? comma : comma - start)));
    if (comma == std::string_view::npos) break;
    start = comma + 1;
  }
  for (size_t i = 0; i < candidates.size(); ++i) {
    if (got == candidates[i]) {
      header_ = candidates[i];
      return static_cast<int>(i);
    }
  }
  // Explain against the candidate with the closest column count.
  size_t best = 0;
  for (size_t i = 1; i < candidates.size(); ++i) {
    const auto diff = [&](size_t k) {
      return std::abs(static_cast<long>(candidates[k].size()) - static_cast<long>(got.size()));
    };
    if (diff(i) < diff(best)) best = i;
  }
  throw DataError(file(), 1, 0, "",
                  "bad header " + QuoteForError(line) + ", expected " + expected_text + " (" +
                      DescribeHeaderDiff(got, candidates[best]) + ")");
}

bool CsvFile::Next(CsvRow* row) {
  int number = 0;
  if (pending_empty_ > 0) {  // an empty line with rows after it: a row of its own
    line_.clear();
    number = held_line_number_ - pending_empty_--;
  } else if (has_held_) {
    line_ = std::move(held_);
    number = held_line_number_;
    has_held_ = false;
  } else {
    if (!lines_.Next(&line_)) return false;
    number = lines_.line_number();
    if (line_.empty()) {
      // Empty lines at the end of the file are tolerated; elsewhere they are rows.
      int empties = 1;
      while (lines_.Next(&held_) && held_.empty()) ++empties;
      if (held_.empty()) return false;
      has_held_ = true;
      held_line_number_ = lines_.line_number();
      pending_empty_ = empties - 1;
    }
  }
  row->file_ = &lines_.file();
  row->header_ = &header_;
  row->line_ = number;
  row->fields_.clear();
  const std::string_view line = line_;
  size_t start = 0;
  while (true) {
    const size_t comma = line.find(',', start);
    row->fields_.push_back(
        Trim(line.substr(start, comma == std::string_view::npos ? comma : comma - start)));
    if (comma == std::string_view::npos) break;
    start = comma + 1;
  }
  return true;
}

CsvFile OpenCsv(const std::string& path) { return CsvFile(OpenLines(path)); }

// Splits a data line into fields at runs of spaces/tabs and at single commas.
// Returns false (and the 0-based index of the bad field) for an empty comma field.
bool SplitSpaceFields(std::string_view line,
                      std::vector<std::string_view>* fields,
                      int* bad_field) {
  fields->clear();
  size_t i = 0;
  bool after_comma = false;
  while (true) {
    while (i < line.size() && (line[i] == ' ' || line[i] == '\t')) ++i;
    if (i == line.size()) {
      if (after_comma) {
        *bad_field = static_cast<int>(fields->size());
        return false;
      }
      return true;
    }
    if (line[i] == ',') {
      if (after_comma || fields->empty()) {
        *bad_field = static_cast<int>(fields->size());
        return false;
      }
      after_comma = true;
      ++i;
      continue;
    }
    const size_t start = i;
    while (i < line.size() && line[i] != ' ' && line[i] != '\t' && line[i] != ',') ++i;
    fields->push_back(line.substr(start, i - start));
    after_comma = false;
  }
}

}  // namespace rovar::io
