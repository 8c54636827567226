// The learned runtime in a build without libtorch (-DROVAR_WITH_TORCH=OFF).
#include "rovar/learned/runtime.hpp"

namespace rovar::learned {

RuntimeInfo Runtime() { return RuntimeInfo{}; }

bool Configure(const RuntimeOptions& options, std::string* error) {
  if (!options.IsValid(error)) return false;
  if (error) *error = NotBuiltInMessage("the learned runtime");
  return false;
}

}  // namespace rovar::learned
