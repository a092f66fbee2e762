#include "study_commands.h"

#include "stop_signal.h"

#include <filesystem>
#include <iostream>

#include "kinetune/toolbox/io/atomic_file.h"
#include "kinetune/toolbox/config/study_config.h"
#include "kinetune/toolbox/study/study_report.h"
#include "kinetune/toolbox/study/study_results.h"
#include "kinetune/toolbox/study/study_runner.h"
#ifdef KINETUNE_WITH_MPI
#include "kinetune/toolbox/study/study_mpi.h"
#endif

namespace kinetune::cli {

CLI::App* AddStudyCommand(CLI::App& app, StudyArgs& args) {
  auto* cmd = app.add_subcommand(
      "study", "run a study (cases x solvers x seeds), resumable; writes results and a report");
  cmd->add_option("study", args.study_file, "study file (JSON)")->required();
  cmd->add_option("--output,-o", args.output,
                  "folder for results.jsonl and report/ (default: out/<study name>)");
  cmd->add_option("--jobs,-j", args.jobs,
                  "runs in parallel (default: all cores); under mpirun, per rank")
      ->check(CLI::Range(0, 1024));
  cmd->add_flag("--force", args.force,
                "start the results anew when they belong to another (or an edited) study");
  cmd->add_flag("--no-report", args.no_report, "do not write the report at the end");
  cmd->add_flag("--quiet,-q", args.quiet, "no progress lines");
  return cmd;
}

CLI::App* AddReportCommand(CLI::App& app, ReportArgs& args) {
  auto* cmd = app.add_subcommand("report", "statistics, figures and a Markdown report of a study");
  cmd->add_option("results", args.results_file, "results.jsonl written by kinetune study")
      ->required();
  cmd->add_option("--output,-o", args.output, "report folder (default: report/ beside it)");
  return cmd;
}

int RunStudyCommand(const StudyArgs& args, int* argc, char*** argv) {
  const toolbox::StudyConfig study = toolbox::LoadStudyConfig(args.study_file);
  const std::filesystem::path folder =
      args.output.empty() ? std::filesystem::path("out") / study.name
                          : std::filesystem::path(args.output);
  toolbox::PrepareOutputFolder(folder.string(), "study output folder");
  const std::string results_path = (folder / "results.jsonl").string();
  toolbox::StudyRunOptions options;
  options.jobs = args.jobs;
  options.progress = args.quiet ? nullptr : &std::cerr;
  options.stop = &InstallStopHandlers();

  toolbox::StudyRunCount count;
  bool coordinator = true;
#ifdef KINETUNE_WITH_MPI
  toolbox::MpiSession mpi(argc, argv);
  if (mpi.active() && mpi.size() > 1) {
    count = toolbox::RunStudyMpi(mpi, study, results_path, args.force, options);
    coordinator = mpi.rank() == 0;
  } else
#else
  (void)argc;
  (void)argv;
#endif
  {
    toolbox::StudyResultsFile results(results_path, study.name, study.Fingerprint(), args.force);
    count = toolbox::RunStudy(study, results, options);
  }
  if (!coordinator) return 0;
  if (count.interrupted) {
    std::cerr << "kinetune: study interrupted; " << count.skipped + count.done << "/"
              << count.total << " runs are in " << results_path
              << "; run the same command again to resume\n";
    return 130;
  }
  std::cerr << "kinetune: study " << study.name << ": " << count.done << " runs now, "
            << count.skipped << " already done; results in " << results_path << "\n";
  if (!count.runs_by_rank.empty()) {
    std::cerr << "kinetune: runs by MPI rank:";
    for (std::size_t r = 0; r < count.runs_by_rank.size(); ++r) {
      std::cerr << " " << r << ": " << count.runs_by_rank[r];
    }
    std::cerr << "\n";
  }
  if (!args.no_report) {
    const std::string report =
        toolbox::WriteStudyReport(results_path, (folder / "report").string(), study.targets);
    std::cerr << "kinetune: report in " << report << "\n";
  }
  return 0;
}

int RunReportCommand(const ReportArgs& args) {
  const std::filesystem::path results(args.results_file);
  const std::string folder =
      args.output.empty() ? (results.parent_path() / "report").string() : args.output;
  // Written first: "report in" is printed only for a report that exists.
  const std::string written = toolbox::WriteStudyReport(args.results_file, folder);
  std::cerr << "kinetune: report in " << written << "\n";
  return 0;
}

}  // namespace kinetune::cli
