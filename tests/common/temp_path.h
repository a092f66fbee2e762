#pragma once
// A temporary path of the running test's own: ctest runs tests as separate processes in
// parallel (-j), and several builds' suites may run at once, so a fixed name in /tmp races.

#include <unistd.h>

#include <filesystem>
#include <string>

#include <gtest/gtest.h>

namespace kinetune::test_support {

/// temp_directory_path() / "<stem>-<test suite>.<test name>-<pid>".
inline std::filesystem::path TestTempPath(const std::string& stem) {
  const ::testing::TestInfo* info = ::testing::UnitTest::GetInstance()->current_test_info();
  // Appended piecewise: GCC 12 at -O3 warns falsely (-Wrestrict) on chained operator+.
  std::string name = stem;
  if (info != nullptr) {
    name += '-';
    name += info->test_suite_name();
    name += '.';
    name += info->name();
  }
  name += '-';
  name += std::to_string(::getpid());
  return std::filesystem::temp_directory_path() / name;
}

}  // namespace kinetune::test_support
