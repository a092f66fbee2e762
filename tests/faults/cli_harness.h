#pragma once
// Running the built `kinetune` program as a user does, for the fault-injection tests: exit
// status and output, a per-test scratch folder, the folder's entries (to prove nothing
// half-written is left), and a child with a file-size limit (a full disk, as root can still
// hit it: permission bits do not stop root, RLIMIT_FSIZE does).

#include <signal.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "common/cli_runner.h"

namespace kinetune::faults {

namespace fs = std::filesystem;

using test_support::CliResult;
inline CliResult Kinetune(const std::string& args) { return test_support::RunKinetune(args); }

/// Starts kinetune with `args`, stdout and stderr to `log`; `file_size_limit` > 0 caps every
/// file it writes (writes beyond fail with EFBIG, SIGXFSZ ignored). Returns the pid.
inline pid_t StartKinetune(const std::vector<std::string>& args, const std::string& log,
                           rlim_t file_size_limit = 0) {
  const pid_t pid = ::fork();
  if (pid != 0) return pid;
  std::vector<char*> argv;
  argv.push_back(const_cast<char*>(KINETUNE_CLI));
  for (const auto& a : args) argv.push_back(const_cast<char*>(a.c_str()));
  argv.push_back(nullptr);
  FILE* out = std::fopen(log.c_str(), "w");
  if (out == nullptr) ::_exit(126);
  ::dup2(::fileno(out), STDOUT_FILENO);
  ::dup2(::fileno(out), STDERR_FILENO);
  if (file_size_limit > 0) {
    ::signal(SIGXFSZ, SIG_IGN);
    const rlimit limit{file_size_limit, file_size_limit};
    ::setrlimit(RLIMIT_FSIZE, &limit);
  }
  ::execv(KINETUNE_CLI, argv.data());
  ::_exit(127);
}

/// Waits for `pid` at most `seconds` (then kills it and fails); returns its exit status, or
/// -1 when a signal ended it.
inline int WaitFor(pid_t pid, int seconds) {
  int status = 0;
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(seconds);
  pid_t done = 0;
  while ((done = ::waitpid(pid, &status, WNOHANG)) == 0 &&
         std::chrono::steady_clock::now() < deadline) {
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  if (done == 0) {
    ::kill(pid, SIGKILL);
    ::waitpid(pid, &status, 0);
    ADD_FAILURE() << "kinetune did not finish within " << seconds << " s";
    return -2;
  }
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

inline std::string ReadText(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream text;
  text << in.rdbuf();
  return text.str();
}

inline int CountLines(const fs::path& path) {
  const std::string text = ReadText(path);
  return static_cast<int>(std::count(text.begin(), text.end(), '\n'));
}

/// A fresh folder per test (and process), removed afterwards.
class FaultTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() /
           ("kinetune-faults-" +
            std::string(::testing::UnitTest::GetInstance()->current_test_info()->name()) + "-" +
            std::to_string(::getpid()));
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }
  std::string Path(const std::string& name) const { return (dir_ / name).string(); }
  void Write(const std::string& name, const std::string& text) const {
    std::ofstream(dir_ / name, std::ios::binary) << text;
  }
  /// Names in `folder` (default: the test folder), hidden ones included, sorted.
  std::vector<std::string> Entries(const std::string& folder = "") const {
    std::vector<std::string> names;
    for (const auto& e : fs::directory_iterator(folder.empty() ? dir_ : dir_ / folder)) {
      names.push_back(e.path().filename().string());
    }
    std::sort(names.begin(), names.end());
    return names;
  }
  fs::path dir_;
};

}  // namespace kinetune::faults
