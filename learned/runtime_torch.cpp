// The learned runtime with libtorch built in.
#include <torch/torch.h>
#include <torch/version.h>

#include "rovar/learned/runtime.hpp"

namespace rovar::learned {

RuntimeInfo Runtime() {
  RuntimeInfo info;
  info.available = true;
  info.torch_version = std::to_string(TORCH_VERSION_MAJOR) + "." +
                       std::to_string(TORCH_VERSION_MINOR) + "." +
                       std::to_string(TORCH_VERSION_PATCH);
  info.threads = torch::get_num_threads();
  return info;
}

bool Configure(const RuntimeOptions& options, std::string* error) {
  if (!options.IsValid(error)) return false;
  torch::manual_seed(options.seed);
  if (options.threads > 0) torch::set_num_threads(options.threads);
  at::globalContext().setDeterministicAlgorithms(true, /*warn_only=*/false);
  return true;
}

}  // namespace rovar::learned
