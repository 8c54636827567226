#pragma once
// Runs the `rovar` tool (the test target defines ROVAR_BINARY, its path) and captures
// what it prints; for end-to-end tests of the CLI.
#include <sys/wait.h>

#include <cstdio>
#include <string>

namespace rovar::testing {

struct RovarResult {
  int status = -1;
  std::string output;  // stdout and stderr together
};

inline RovarResult RunRovar(const std::string& args) {
  const std::string command = std::string(ROVAR_BINARY) + " " + args + " 2>&1";
  RovarResult result;
  FILE* pipe = popen(command.c_str(), "r");
  if (pipe == nullptr) return result;
  char buffer[4096];
  size_t n;
  while ((n = fread(buffer, 1, sizeof(buffer), pipe)) > 0) result.output.append(buffer, n);
  const int status = pclose(pipe);
  result.status = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  return result;
}

}  // namespace rovar::testing
