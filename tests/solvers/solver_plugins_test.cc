// Solver plugins (registry.h, AddSolverPlugin): loaded only when a name is missing, tried
// once, and a plugin that does not load is named in the error, never a crash.

#include <algorithm>
#include <string>

#include <gtest/gtest.h>

#include "kinetune/solvers/registry.h"

namespace kinetune::solvers {
namespace {

TEST(SolverPlugins, AMissingPluginIsNamedAndTheBuiltinsStillWork) {
  AddSolverPlugin("/nonexistent/kinetune_test_plugin.so");
  EXPECT_TRUE(HasSolver("cfa_abc"));  // a builtin: no plugin is needed, none is loaded
  ASSERT_NE(MakeSolver("abc", {{"max_evaluations", 10.0}}), nullptr);
  std::string error;
  EXPECT_EQ(MakeSolver("pagmo_from_a_missing_plugin", {}, &error), nullptr);
  EXPECT_NE(error.find("unknown solver 'pagmo_from_a_missing_plugin'"), std::string::npos) << error;
  EXPECT_NE(error.find("plugin /nonexistent/kinetune_test_plugin.so did not load"),
            std::string::npos) << error;
  EXPECT_FALSE(HasSolver("pagmo_from_a_missing_plugin"));
  // Tried once: the names are listed without a second attempt, and still hold the builtins.
  const auto names = SolverNames();
  EXPECT_NE(std::find(names.begin(), names.end(), "firefly"), names.end());
}

}  // namespace
}  // namespace kinetune::solvers
