#pragma once
// Strict YAML files of named scalar parameters (src/io internal): the simulator's model
// files (config/sim/*.yaml) are flat maps `name: number`, where every key of the
// parameter struct must be present once and no other key may appear. One table of
// fields per struct drives load, save and comparison, so a new parameter is one line.
// Errors are DataError with the file, line, column and key.

#include <yaml-cpp/yaml.h>

#include <functional>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include "rovar/error.hpp"

namespace rovar::io {

// One parameter: its key and the member it fills (exactly one of real / integer / flag).
template <class Params>
struct ParamField {
  const char* name;
  double Params::*real = nullptr;
  int Params::*integer = nullptr;
  const char* doc = "";  // written as a trailing comment by WriteParamFields (may be empty)
  bool Params::*flag = nullptr;
};

template <class Params>
ParamField<Params> RealField(const char* name, double Params::*member, const char* doc = "") {
  return {name, member, nullptr, doc};
}
template <class Params>
ParamField<Params> IntegerField(const char* name, int Params::*member, const char* doc = "") {
  return {name, nullptr, member, doc};
}
template <class Params>
ParamField<Params> FlagField(const char* name, bool Params::*member, const char* doc = "") {
  return {name, nullptr, nullptr, doc, member};
}

[[noreturn]] void FailAtYaml(const std::string& path,
                             const YAML::Mark& mark,
                             const std::string& key,
                             const std::string& message);

// The file's root, which must be a map ("expected a map of <what>" otherwise).
YAML::Node LoadYamlMap(const std::string& path, const std::string& what);

double YamlNumber(const std::string& path, const YAML::Node& node, const std::string& key);
int YamlInteger(const std::string& path, const YAML::Node& node, const std::string& key);
bool YamlFlag(const std::string& path, const YAML::Node& node, const std::string& key);

// The shortest decimal text that reads back as exactly `value`.
std::string ExactText(double value);

// Reads every key of `root` into *params. Keys not in `fields` go to `extra` (which
// returns false for a key it does not know either: "unknown key"); every field must be
// present exactly once ("duplicate key", "missing key").
template <class Params>
void ReadParamFields(const std::string& path,
                     const YAML::Node& root,
                     const std::vector<ParamField<Params>>& fields,
                     Params* params,
                     const std::function<bool(const std::string&, const YAML::Node&)>& extra = {}) {
  std::set<std::string> seen;
  for (const auto& item : root) {
    const std::string key = item.first.Scalar();
    if (!seen.insert(key).second) FailAtYaml(path, item.first.Mark(), key, "duplicate key");
    const ParamField<Params>* field = nullptr;
    for (const ParamField<Params>& f : fields) {
      if (key == f.name) field = &f;
    }
    if (field == nullptr) {
      if (extra && extra(key, item.second)) continue;
      FailAtYaml(path, item.first.Mark(), key, "unknown key");
    }
    if (field->real != nullptr) {
      params->*field->real = YamlNumber(path, item.second, key);
    } else if (field->integer != nullptr) {
      params->*field->integer = YamlInteger(path, item.second, key);
    } else {
      params->*field->flag = YamlFlag(path, item.second, key);
    }
  }
  for (const ParamField<Params>& f : fields) {
    if (seen.count(f.name) == 0) throw DataError(path, 0, 0, f.name, "missing key");
  }
}

// `name: value` lines (exact decimals), each followed by "  # doc" where doc is set.
template <class Params>
void WriteParamFields(const Params& params,
                      const std::vector<ParamField<Params>>& fields,
                      std::ostream& out) {
  for (const ParamField<Params>& f : fields) {
    out << f.name << ": ";
    if (f.real != nullptr) {
      out << ExactText(params.*f.real);
    } else if (f.integer != nullptr) {
      out << params.*f.integer;
    } else {
      out << (params.*f.flag ? "true" : "false");
    }
    if (f.doc != nullptr && f.doc[0] != '\0') out << "  # " << f.doc;
    out << "\n";
  }
}

template <class Params>
bool SameParamFields(const Params& a,
                     const Params& b,
                     const std::vector<ParamField<Params>>& fields) {
  for (const ParamField<Params>& f : fields) {
    const bool same = f.real != nullptr      ? a.*f.real == b.*f.real
                      : f.integer != nullptr ? a.*f.integer == b.*f.integer
                                             : a.*f.flag == b.*f.flag;
    if (!same) return false;
  }
  return true;
}

// Writes `text` to `path` (DataError when it cannot).
void WriteTextFile(const std::string& path, const std::string& text);

}  // namespace rovar::io
