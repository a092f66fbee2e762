#include "suite_command.h"

#include <filesystem>
#include <iostream>

#include "kinetune/models/sampled_trajectory.h"
#include "kinetune/toolbox/config/case_builder.h"
#include "kinetune/toolbox/config/suite_config.h"
#include "kinetune/toolbox/io/atomic_file.h"

namespace kinetune::cli {

// Samples every 0.1 s (and the last instant): fine enough that the CSV's linear
// interpolation stays within millimetres of the path at a robot's speeds.
constexpr double kCsvStep = 0.1;

int RunShowSuiteCommand(const ShowSuiteArgs& args) {
  const toolbox::SuiteConfig suite = toolbox::LoadSuiteConfig(args.suite);
  const std::vector<toolbox::CaseConfig> cases = toolbox::GenerateSuite(suite);
  nlohmann::json out = {{"suite", suite.ToJson()}, {"cases", nlohmann::json::array()}};
  for (const auto& c : cases) out["cases"].push_back(c.ToJson());
  if (!args.paths_dir.empty()) {
    toolbox::PrepareOutputFolder(args.paths_dir, "--paths");
    for (const auto& c : cases) {
      const double duration_s = (c.timing.horizon + c.timing.reference_lead + 1) * c.timing.dt_s;
      const std::filesystem::path csv = std::filesystem::path(args.paths_dir) / (c.name + ".csv");
      toolbox::WriteFileAtomically(csv.string(),
                                   models::SampleAsCsv(*toolbox::MakeTrajectory(c.trajectory),
                                                       duration_s, kCsvStep));
      toolbox::CaseConfig tracked = c;
      tracked.trajectory = toolbox::TrajectoryConfig{};
      tracked.trajectory.type = "csv";
      tracked.trajectory.csv_file = c.name + ".csv";  // relative to the case file
      toolbox::WriteFileAtomically(
          (std::filesystem::path(args.paths_dir) / (c.name + ".json")).string(),
          tracked.ToJson().dump(2) + "\n");
    }
    std::cerr << "kinetune show-suite: wrote " << cases.size() << " paths (CSV) and case files to "
              << args.paths_dir << "\n";
  }
  std::cout << out.dump(2) << "\n";
  return 0;
}

}  // namespace kinetune::cli
