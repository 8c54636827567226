#pragma once
// Command-line flags of one `rovar` verb: `--name value`, `--name=value`, `--switch`,
// and positional arguments. Each verb declares its flags; anything else is an error
// that lists what the verb accepts.

#include <string>
#include <vector>

namespace rovar::app {

struct FlagSpec {
  std::string name;        // without the leading dashes
  std::string value_name;  // "" for a switch
  std::string help;
  std::string default_value;  // shown in --help; "" = required or unset
  std::string alias = "";     // a second name for the same flag ("" = none)
};

class Flags {
 public:
  // Parses args; throws DataError for unknown flags or a missing value.
  Flags(const std::vector<std::string>& args, const std::vector<FlagSpec>& specs);

  bool Has(const std::string& name) const;
  // The value given, else the spec's default; throws DataError when neither exists.
  std::string Get(const std::string& name) const;
  std::string GetOr(const std::string& name, const std::string& fallback) const;
  double GetDouble(const std::string& name) const;
  int GetInt(const std::string& name) const;
  uint64_t GetUint64(const std::string& name) const;
  // Every value given for a flag, in order, commas splitting too ("a,b" -> a, b).
  std::vector<std::string> GetAll(const std::string& name) const;
  const std::vector<std::string>& positionals() const { return positionals_; }

 private:
  const FlagSpec* Find(const std::string& name) const;
  std::vector<FlagSpec> specs_;
  std::vector<std::pair<std::string, std::string>> values_;
  std::vector<std::string> positionals_;
};

// "  --name VALUE   help (default: x)" lines for a verb's --help.
std::string FlagsHelp(const std::vector<FlagSpec>& specs);

}  // namespace rovar::app
