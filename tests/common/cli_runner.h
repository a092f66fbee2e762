#pragma once
// Running the built `kinetune` program as a user does (KINETUNE_CLI, set by
// kinetune_add_test_binary): its exit status and everything it printed.

#include <sys/wait.h>

#include <array>
#include <cstdio>
#include <string>

namespace kinetune::test_support {

struct CliResult {
  int status;       // exit status; -1 if killed by a signal
  std::string out;  // stdout and stderr together
};

/// Runs `kinetune ARGS` through the shell (ARGS as a shell would split it).
inline CliResult RunKinetune(const std::string& args) {
  const std::string command = std::string(KINETUNE_CLI) + " " + args + " 2>&1";
  FILE* pipe = popen(command.c_str(), "r");
  std::string out;
  std::array<char, 4096> buffer;
  while (std::fgets(buffer.data(), buffer.size(), pipe) != nullptr) out += buffer.data();
  const int status = pclose(pipe);
  return {WIFEXITED(status) ? WEXITSTATUS(status) : -1, out};
}

}  // namespace kinetune::test_support
