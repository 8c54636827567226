#include "io/yaml_params.hpp"

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>

#include "rovar/io/output.hpp"

namespace rovar::io {

void FailAtYaml(const std::string& path,
                const YAML::Mark& mark,
                const std::string& key,
                const std::string& message) {
  const int line = mark.line >= 0 ? mark.line + 1 : 0;
  const int column = mark.column >= 0 ? mark.column + 1 : 0;
  throw DataError(path, line, column, key, message);
}

YAML::Node LoadYamlMap(const std::string& path, const std::string& what) {
  YAML::Node root;
  try {
    root = YAML::LoadFile(path);
  } catch (const YAML::BadFile&) {
    throw DataError(path, 0, 0, "", "cannot open file");
  } catch (const YAML::Exception& e) {
    FailAtYaml(path, e.mark, "", e.msg);
  }
  if (!root.IsMap()) FailAtYaml(path, root.Mark(), "", "expected a map of " + what);
  return root;
}

double YamlNumber(const std::string& path, const YAML::Node& node, const std::string& key) {
  try {
    if (!node.IsScalar()) throw YAML::Exception(node.Mark(), "not a scalar");
    return node.as<double>();
  } catch (const YAML::Exception&) {
    FailAtYaml(path, node.Mark(), key, "expected a number");
  }
}

int YamlInteger(const std::string& path, const YAML::Node& node, const std::string& key) {
  try {
    if (!node.IsScalar()) throw YAML::Exception(node.Mark(), "not a scalar");
    return node.as<int>();
  } catch (const YAML::Exception&) {
    FailAtYaml(path, node.Mark(), key, "expected an integer");
  }
}

bool YamlFlag(const std::string& path, const YAML::Node& node, const std::string& key) {
  try {
    if (!node.IsScalar()) throw YAML::Exception(node.Mark(), "not a scalar");
    return node.as<bool>();
  } catch (const YAML::Exception&) {
    FailAtYaml(path, node.Mark(), key, "expected true or false");
  }
}

std::string ExactText(double value) {
  char buffer[32];
  for (int precision = 1; precision <= 17; ++precision) {
    std::snprintf(buffer, sizeof(buffer), "%.*g", precision, value);
    if (std::strtod(buffer, nullptr) == value) break;
  }
  return buffer;
}

void WriteTextFile(const std::string& path, const std::string& text) {
  WriteFileAtomically(path, text);
}

}  // namespace rovar::io
