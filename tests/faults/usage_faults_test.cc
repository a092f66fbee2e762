// Fault injection, the command line: every usage error (missing or unknown option, unknown
// command, a value outside its range or list) is bad input, exit 2 with one message naming
// the option -- the documented contract -- while --help and --version still exit 0.

#include "cli_harness.h"

namespace kinetune::faults {
namespace {

class Usage : public FaultTest {};

TEST_F(Usage, UsageErrorsExitTwoNamingTheOption) {
  const std::string weights = std::string(KINETUNE_SOURCE_DIR) + "/examples/weights/zero.txt";
  const struct {
    std::string args;
    std::string message;
  } cases[] = {
      {"evaluate --case paper-circle", "--weights is required"},
      {"frobnicate", "A subcommand is required"},
      {"", "A subcommand is required"},
      {"design paper-circle-cfa-abc --seed -3", "--seed"},
      {"design paper-circle-cfa-abc --budget many", "--budget"},
      {"evaluate --case paper-circle --weights " + weights + " --integrator rk4", "rk4"},
      {"study x.json --jobs 5000", "--jobs"},
      {"evaluate --case paper-circle --weights " + weights + " --no-such-flag", "--no-such-flag"},
  };
  for (const auto& c : cases) {
    const CliResult r = Kinetune(c.args);
    EXPECT_EQ(r.status, 2) << c.args << ": " << r.out;
    EXPECT_NE(r.out.find(c.message), std::string::npos) << c.args << ": " << r.out;
  }
  EXPECT_EQ(Kinetune("--help").status, 0);
  EXPECT_EQ(Kinetune("--version").status, 0);
  EXPECT_EQ(Kinetune("design --help").status, 0);
}

}  // namespace
}  // namespace kinetune::faults
