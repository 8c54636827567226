#include "testing/expect_yaml_error.hpp"

#include <gtest/gtest.h>

#include "rovar/error.hpp"
#include "testing/temp_dir.hpp"

namespace rovar::testing {

void ExpectYamlError(const std::string& yaml,
                     const std::function<void(const std::string& path)>& load,
                     const std::string& field,
                     const std::string& text) {
  TempDir dir;
  const std::string path = dir.File("bad.yaml");
  WriteFile(path, yaml);
  try {
    load(path);
    ADD_FAILURE() << "no error for field '" << field << "'";
  } catch (const DataError& e) {
    const std::string what = e.what();
    EXPECT_EQ(e.file(), path) << what;
    EXPECT_EQ(e.field(), field) << what;
    EXPECT_NE(what.find(path), std::string::npos) << what;
    EXPECT_NE(what.find(text), std::string::npos) << what;
  }
}

}  // namespace rovar::testing
