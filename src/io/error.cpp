#include "rovar/error.hpp"

#include <utility>

namespace rovar {
namespace {

std::string Compose(const std::string& file,
                    int line,
                    int column,
                    const std::string& field,
                    const std::string& message) {
  std::string out = file;
  if (line > 0) out += ":" + std::to_string(line);
  if (column > 0) out += ":" + std::to_string(column);
  if (!field.empty()) out += (out.empty() ? "(" : " (") + field + ")";
  if (!out.empty()) out += ": ";
  return out + message;
}

}  // namespace

DataError::DataError(std::string file, int line, int column, std::string field, std::string message)
    : std::runtime_error(Compose(file, line, column, field, message)),
      file_(std::move(file)),
      line_(line),
      column_(column),
      field_(std::move(field)),
      message_(std::move(message)) {}

DataError::DataError(const std::string& message) : std::runtime_error(message), message_(message) {}

}  // namespace rovar
