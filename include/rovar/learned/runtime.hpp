#pragma once
// The torch-free face of the learned module's runtime: whether libtorch is built in,
// its version, and the one place that seeds it and sets its thread count, so training and
// inference are reproducible (fixed seeds, deterministic kernels). When rovar is built
// with -DROVAR_WITH_TORCH=OFF, `available` is false and Configure fails with a clear
// message; the learned trackers use this to say they are not built in.

#include <cstdint>
#include <string>

namespace rovar::learned {

struct RuntimeInfo {
  bool available = false;     // built with libtorch
  std::string torch_version;  // "1.13.0", or "" when not built in
  int threads = 0;            // intra-op threads in use
};

struct RuntimeOptions {
  uint64_t seed = 42;  // torch::manual_seed
  int threads = 1;     // intra-op threads; 0 keeps libtorch's default
  bool IsValid(std::string* error) const;
};

RuntimeInfo Runtime();

// Seeds libtorch and sets its thread count and deterministic algorithms. Returns false
// with *error set when libtorch is not built in or the options are invalid.
bool Configure(const RuntimeOptions& options, std::string* error);

// The line the CLI prints when a learned feature is asked for in a build without torch.
std::string NotBuiltInMessage(const std::string& feature);

}  // namespace rovar::learned
