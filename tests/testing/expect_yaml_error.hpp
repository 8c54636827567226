#pragma once
// The strict-file tests' one check: a loader given a malformed YAML file throws a
// DataError that names the file and the field.
//
//   ExpectYamlError(good + "bogus: 1\n", [](const std::string& p) { LoadX(p); }, "bogus",
//                   "unknown key");
//
// writes `yaml` to a scratch file, calls load on its path, and fails the test unless that
// throws DataError with file() the path, field() `field` ("" for an error of the whole
// file, e.g. a value the loader's IsValid rejects) and a message holding the path and
// `text` (when not empty).

#include <functional>
#include <string>

namespace rovar::testing {

void ExpectYamlError(const std::string& yaml,
                     const std::function<void(const std::string& path)>& load,
                     const std::string& field,
                     const std::string& text = "");

}  // namespace rovar::testing
