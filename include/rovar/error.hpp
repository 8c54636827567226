#pragma once
// The one exception type rovar throws at its I/O boundaries (readers, config loaders).
// The CLI catches it and prints what() as a single line. Library code inside the online
// loop never throws; it rejects and counts bad measurements instead.

#include <stdexcept>
#include <string>

namespace rovar {

class DataError : public std::runtime_error {
 public:
  // what() reads "FILE:LINE:COLUMN (FIELD): MESSAGE", leaving out the parts not given
  // (line and column are 1-based; 0 means unknown).
  DataError(std::string file, int line, int column, std::string field, std::string message);
  explicit DataError(const std::string& message);

  const std::string& file() const { return file_; }
  int line() const { return line_; }
  int column() const { return column_; }
  const std::string& field() const { return field_; }
  const std::string& message() const { return message_; }

 private:
  std::string file_;
  int line_ = 0;
  int column_ = 0;
  std::string field_;
  std::string message_;
};

}  // namespace rovar
