#include "flags.hpp"

#include <cerrno>
#include <cstdlib>

#include "rovar/error.hpp"

namespace rovar::app {

Flags::Flags(const std::vector<std::string>& args, const std::vector<FlagSpec>& specs)
    : specs_(specs) {
  for (size_t i = 0; i < args.size(); ++i) {
    const std::string& arg = args[i];
    if (arg.rfind("--", 0) != 0 || arg.size() == 2) {
      positionals_.push_back(arg);
      continue;
    }
    std::string name = arg.substr(2), value;
    const size_t eq = name.find('=');
    const bool inline_value = eq != std::string::npos;
    if (inline_value) {
      value = name.substr(eq + 1);
      name = name.substr(0, eq);
    }
    const FlagSpec* spec = Find(name);
    if (spec == nullptr) {
      throw DataError("unknown flag --" + name + "; this command takes:\n" + FlagsHelp(specs_));
    }
    if (spec->value_name.empty()) {
      if (inline_value) throw DataError("flag --" + name + " takes no value");
      value = "1";
    } else if (!inline_value) {
      if (i + 1 >= args.size()) {
        throw DataError("flag --" + name + " needs a value (" + spec->value_name + ")");
      }
      value = args[++i];
    }
    values_.emplace_back(spec->name, value);
  }
}

const FlagSpec* Flags::Find(const std::string& name) const {
  for (const FlagSpec& spec : specs_) {
    if (spec.name == name || (!spec.alias.empty() && spec.alias == name)) return &spec;
  }
  return nullptr;
}

bool Flags::Has(const std::string& name) const {
  for (const auto& [key, value] : values_) {
    if (key == name) return true;
  }
  return false;
}

std::string Flags::Get(const std::string& name) const {
  for (auto it = values_.rbegin(); it != values_.rend(); ++it) {
    if (it->first == name) return it->second;
  }
  const FlagSpec* spec = Find(name);
  if (spec != nullptr && !spec->default_value.empty()) return spec->default_value;
  throw DataError("missing required flag --" + name);
}

std::string Flags::GetOr(const std::string& name, const std::string& fallback) const {
  return Has(name) || (Find(name) && !Find(name)->default_value.empty()) ? Get(name) : fallback;
}

double Flags::GetDouble(const std::string& name) const {
  const std::string text = Get(name);
  char* end = nullptr;
  errno = 0;
  const double value = std::strtod(text.c_str(), &end);
  if (text.empty() || *end != '\0' || errno != 0) {
    throw DataError("flag --" + name + ": expected a number, got '" + text + "'");
  }
  return value;
}

int Flags::GetInt(const std::string& name) const {
  const std::string text = Get(name);
  char* end = nullptr;
  errno = 0;
  const long value = std::strtol(text.c_str(), &end, 10);
  if (text.empty() || *end != '\0' || errno != 0 || value < -1000000000L || value > 1000000000L) {
    throw DataError("flag --" + name + ": expected an integer, got '" + text + "'");
  }
  return static_cast<int>(value);
}

uint64_t Flags::GetUint64(const std::string& name) const {
  const std::string text = Get(name);
  char* end = nullptr;
  errno = 0;
  const unsigned long long value = std::strtoull(text.c_str(), &end, 10);
  if (text.empty() || text[0] == '-' || *end != '\0' || errno != 0) {
    throw DataError("flag --" + name + ": expected a non-negative integer, got '" + text + "'");
  }
  return static_cast<uint64_t>(value);
}

std::vector<std::string> Flags::GetAll(const std::string& name) const {
  std::vector<std::string> out;
  for (const auto& [key, value] : values_) {
    if (key != name) continue;
    size_t start = 0;
    while (start <= value.size()) {
      const size_t comma = value.find(',', start);
      const std::string item =
          value.substr(start, comma == std::string::npos ? std::string::npos : comma - start);
      if (!item.empty()) out.push_back(item);
      if (comma == std::string::npos) break;
      start = comma + 1;
    }
  }
  return out;
}

std::string FlagsHelp(const std::vector<FlagSpec>& specs) {
  std::string out;
  for (const FlagSpec& spec : specs) {
    std::string left = "  --" + spec.name + (spec.value_name.empty() ? "" : " " + spec.value_name);
    if (left.size() < 28) left.resize(28, ' ');
    out += left + " " + spec.help;
    if (!spec.default_value.empty()) out += " (default: " + spec.default_value + ")";
    if (!spec.alias.empty()) out += " (also --" + spec.alias + ")";
    out += "\n";
  }
  return out;
}

}  // namespace rovar::app
