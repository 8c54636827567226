// Parts of the learned runtime that do not depend on libtorch.
#include "rovar/learned/runtime.hpp"

namespace rovar::learned {

bool RuntimeOptions::IsValid(std::string* error) const {
  if (threads < 0) {
    if (error) *error = "RuntimeOptions.threads must be >= 0, got " + std::to_string(threads);
    return false;
  }
  return true;
}

std::string NotBuiltInMessage(const std::string& feature) {
  return feature +
         " needs libtorch, and this rovar was built with -DROVAR_WITH_TORCH=OFF; rebuild with "
         "-DROVAR_WITH_TORCH=ON (scripts/bootstrap.sh installs libtorch-dev)";
}

}  // namespace rovar::learned
