#include "io/table.hpp"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <limits>

#include "io/csv.hpp"

namespace rovar::io {
namespace {

namespace fs = std::filesystem;

bool IsDigit(char c) { return c >= '0' && c <= '9'; }

// Reads exactly `min_digits`..`max_digits` digits at text[*i] into *value.
bool Digits(std::string_view text, size_t* i, int min_digits, int max_digits, int* value) {
  int n = 0;
  *value = 0;
  while (*i < text.size() && IsDigit(text[*i]) && n < max_digits) {
    *value = *value * 10 + (text[*i] - '0');
    ++*i;
    ++n;
  }
  return n >= min_digits;
}

bool Expect(std::string_view text, size_t* i, char c) {
  if (*i < text.size() && text[*i] == c) {
    ++*i;
    return true;
  }
  return false;
}

// Days since 1970-01-01 of a proleptic Gregorian date (H. Hinnant's days_from_civil).
int64_t DaysFromCivil(int64_t y, int m, int d) {
  y -= m <= 2;
  const int64_t era = (y >= 0 ? y : y - 399) / 400;
  const int64_t yoe = y - era * 400;
  const int64_t doy = (153 * (m + (m > 2 ? -3 : 9)) + 2) / 5 + d - 1;
  const int64_t doe = yoe * 365 + yoe / 4 - yoe / 100 + doy;
  return era * 146097 + doe - 719468;
}

int DaysInMonth(int y, int m) {
  static const int kDays[12] = {31, 28, 31, 30, 31, 30, 31, 31, 30, 31, 30, 31};
  const bool leap = (y % 4 == 0 && y % 100 != 0) || y % 400 == 0;
  return m == 2 && leap ? 29 : kDays[m - 1];
}

std::string Join(const std::vector<std::string>& items) {
  std::string out;
  for (const std::string& item : items) out += (out.empty() ? "" : ", ") + item;
  return out;
}

}  // namespace

bool ParseDateTimeNs(std::string_view text, int64_t* t_ns, std::string* error) {
  size_t i = 0;
  int year = 0, month = 0, day = 0, hour = 0, minute = 0, second = 0;
  const bool shape =
      Digits(text, &i, 4, 4, &year) && Expect(text, &i, '-') && Digits(text, &i, 2, 2, &month) &&
      Expect(text, &i, '-') && Digits(text, &i, 2, 2, &day) &&
      (Expect(text, &i, ' ') || Expect(text, &i, 'T')) && Digits(text, &i, 1, 2, &hour) &&
      Expect(text, &i, ':') && Digits(text, &i, 2, 2, &minute) && Expect(text, &i, ':') &&
      Digits(text, &i, 2, 2, &second);
  int64_t fraction_ns = 0;
  bool fraction_ok = true;
  if (shape && Expect(text, &i, '.')) {
    int n = 0;
    while (i < text.size() && IsDigit(text[i]) && n < 9) {
      fraction_ns = fraction_ns * 10 + (text[i++] - '0');
      ++n;
    }
    fraction_ok = n > 0;
    for (; n < 9; ++n) fraction_ns *= 10;
  }
  if (!shape || !fraction_ok || i != text.size()) {
    *error = "expected a date-time YYYY-MM-DD HH:MM:SS[.fraction, up to 9 digits], got " +
             QuoteForError(text);
    return false;
  }
  if (year < 1970 || year > 2200 || month < 1 || month > 12 || day < 1 ||
      day > DaysInMonth(year, month) || hour > 23 || minute > 59 || second > 59) {
    *error = "date-time field out of range in " + QuoteForError(text);
    return false;
  }
  const int64_t seconds =
      DaysFromCivil(year, month, day) * 86400 + hour * 3600 + minute * 60 + second;
  *t_ns = seconds * kNsPerSecond + fraction_ns;
  return true;
}

bool ParseDecimalInteger(std::string_view text, int64_t* value, std::string* error) {
  size_t i = 0;
  const bool negative = i < text.size() && text[i] == '-';
  if (i < text.size() && (text[i] == '+' || text[i] == '-')) ++i;
  std::string digits;
  long int_digits = 0;
  while (i < text.size() && IsDigit(text[i])) digits += text[i++], ++int_digits;
  if (i < text.size() && text[i] == '.') {
    ++i;
    while (i < text.size() && IsDigit(text[i])) digits += text[i++];
  }
  long exponent = 0;
  bool ok = !digits.empty();
  if (ok && i < text.size() && (text[i] == 'e' || text[i] == 'E')) {
    ++i;
    const bool exp_negative = i < text.size() && text[i] == '-';
    if (i < text.size() && (text[i] == '+' || text[i] == '-')) ++i;
    const size_t first = i;
    while (i < text.size() && IsDigit(text[i]) && exponent < 1000) {
      exponent = exponent * 10 + (text[i++] - '0');
    }
    ok = i > first;
    if (exp_negative) exponent = -exponent;
  }
  if (!ok || i != text.size()) {
    *error = "expected an integer (decimal, exponent allowed), got " + QuoteForError(text);
    return false;
  }
  const long point = int_digits + exponent;  // digits before the decimal point
  const auto digit_at = [&](long k) -> int {
    return (k >= 0 && k < static_cast<long>(digits.size())) ? digits[k] - '0' : 0;
  };
  constexpr uint64_t kMax = static_cast<uint64_t>(std::numeric_limits<int64_t>::max());
  uint64_t magnitude = 0;
  for (long k = 0; k < point; ++k) {
    const int d = digit_at(k);
    if (magnitude > (kMax - d) / 10) {
      *error = "integer out of range: " + QuoteForError(text);
      return false;
    }
    magnitude = magnitude * 10 + d;
  }
  if (digit_at(point) >= 5) {
    if (magnitude == kMax) {
      *error = "integer out of range: " + QuoteForError(text);
      return false;
    }
    ++magnitude;
  }
  *value = negative ? -static_cast<int64_t>(magnitude) : static_cast<int64_t>(magnitude);
  return true;
}

// ---- Row / Table --------------------------------------------------------------------

DataError Row::Error(int column, const std::string& message) const {
  if (column < 0) return DataError(table_->path(), line_, 0, "", message);
  const auto& header = table_->header();
  const std::string name = column < static_cast<int>(header.size()) ? header[column] : "";
  return DataError(table_->path(), line_, column + 1, name, message);
}

void Row::CheckColumnCount(int count) const {
  if (size() != count) {
    throw Error(-1,
                "expected " + std::to_string(count) + " columns, got " + std::to_string(size()));
  }
}

std::optional<double> Row::TryDouble(int column) const {
  if (column < 0 || column >= size() || Empty(column)) return std::nullopt;
  double value = 0.0;
  std::string error;
  if (!ParseFiniteDouble(Raw(column), &value, &error)) return std::nullopt;
  return value;
}

double Row::Double(int column) const {
  if (column >= size()) throw Error(column, "missing field");
  if (Empty(column)) throw Error(column, "empty field, expected a number");
  double value = 0.0;
  std::string error;
  if (!ParseFiniteDouble(Raw(column), &value, &error)) throw Error(column, error);
  return value;
}

int64_t Row::Integer(int column) const {
  if (column >= size()) throw Error(column, "missing field");
  int64_t value = 0;
  std::string error;
  if (!ParseInt64(Raw(column), &value, &error)) throw Error(column, error);
  return value;
}

int64_t Row::DateTimeNs(int column) const {
  if (column >= size()) throw Error(column, "missing field");
  int64_t value = 0;
  std::string error;
  if (!ParseDateTimeNs(Raw(column), &value, &error)) throw Error(column, error);
  return value;
}

int64_t Row::SecondsNs(int column) const {
  if (column >= size()) throw Error(column, "missing field");
  int64_t value = 0;
  std::string error;
  if (!ParseSecondsToNs(Raw(column), /*lenient=*/true, &value, &error)) throw Error(column, error);
  return value;
}

int64_t Row::DecimalIntegerNs(int column) const {
  if (column >= size()) throw Error(column, "missing field");
  int64_t value = 0;
  std::string error;
  if (!ParseDecimalInteger(Raw(column), &value, &error)) throw Error(column, error);
  if (value < 0) throw Error(column, "negative time " + QuoteForError(Raw(column)));
  return value;
}

Table::Table(const std::string& path, std::string name, TableOptions options)
    : path_(path), name_(std::move(name)), options_(options) {
  if (!fs::is_regular_file(path)) throw DataError(path, 0, 0, "", "missing file " + name_);
  if (!ReadWholeFile(path, &text_)) throw DataError(path, 0, 0, "", "cannot read file");
  if (text_.compare(0, 3, "\xEF\xBB\xBF") == 0) pos_ = 3;
}

void Table::ExpectHeader(const std::vector<std::string>& columns) {
  Row row;
  if (!Next(&row)) throw DataError(path_, 1, 0, "", "empty file, expected a header line");
  std::vector<std::string> got;
  for (std::string_view field : row.fields_) got.emplace_back(field);
  for (size_t k = 0; k < std::max(got.size(), columns.size()); ++k) {
    const std::string expected = k < columns.size() ? columns[k] : "(none)";
    const std::string found = k < got.size() ? got[k] : "(none)";
    if (expected != found) {
      throw DataError(path_, row.line(), static_cast<int>(k) + 1, "",
                      "bad header: column " + std::to_string(k + 1) + " is " +
                          QuoteForError(found) + ", expected " + QuoteForError(expected) +
                          " (header " + Join(columns) + ")");
    }
  }
  header_ = columns;
}

size_t Table::LineCount() const {
  return static_cast<size_t>(std::count(text_.begin(), text_.end(), '\n')) + 1;
}

void Table::ReadHeader() {
  Row row;
  if (!Next(&row)) throw DataError(path_, 1, 0, "", "empty file, expected a header line");
  header_.clear();
  for (std::string_view field : row.fields_) {
    if (std::find(header_.begin(), header_.end(), field) != header_.end()) {
      throw DataError(path_, 1, static_cast<int>(header_.size()) + 1, std::string(field),
                      "repeated column name in the header");
    }
    header_.emplace_back(field);
  }
}

bool Table::Has(const std::string& column) const {
  return std::find(header_.begin(), header_.end(), column) != header_.end();
}

int Table::Column(const std::string& column) const {
  const auto it = std::find(header_.begin(), header_.end(), column);
  if (it == header_.end()) {
    throw DataError(path_, 1, 0, column, "missing column (header " + Join(header_) + ")");
  }
  return static_cast<int>(it - header_.begin());
}

bool Table::Next(Row* row) {
  while (true) {
    if (pos_ >= text_.size()) return false;
    // Empty lines at the very end are not rows.
    if (text_.find_first_not_of("\r\n", pos_) == std::string::npos) return false;
    size_t end = text_.find('\n', pos_);
    if (end == std::string::npos) end = text_.size();
    std::string_view line(text_.data() + pos_, end - pos_);
    if (!line.empty() && line.back() == '\r') line.remove_suffix(1);
    pos_ = end + 1;
    ++line_;
    if (line.empty() && options_.skip_empty_lines) continue;
    row->table_ = this;
    row->line_ = line_;
    row->text_ = line;
    row->fields_.clear();
    if (options_.whitespace_separated) {
      for (size_t i = 0; i < line.size();) {
        if (line[i] == ' ' || line[i] == '\t') {
          ++i;
          continue;
        }
        const size_t begin = i;
        while (i < line.size() && line[i] != ' ' && line[i] != '\t') ++i;
        row->fields_.push_back(line.substr(begin, i - begin));
      }
      return true;
    }
    size_t start = 0;
    while (true) {
      size_t from = start;
      while (from < line.size() && (line[from] == ' ' || line[from] == '\t')) ++from;
      size_t comma;
      std::string_view field;
      if (from < line.size() && line[from] == '"') {
        const size_t close = line.find('"', from + 1);
        if (close == std::string_view::npos) {
          throw DataError(path_, line_, static_cast<int>(row->fields_.size()) + 1, "",
                          "unterminated quote");
        }
        field = line.substr(from + 1, close - from - 1);
        comma = line.find(',', close);
      } else {
        comma = line.find(',', start);
        field = Trim(line.substr(start, comma == std::string_view::npos ? comma : comma - start));
      }
      row->fields_.push_back(field);
      if (comma == std::string_view::npos) break;
      start = comma + 1;
    }
    return true;
  }
}

}  // namespace rovar::io
