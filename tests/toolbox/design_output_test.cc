// The design pipeline in-process: RunDesign's result and the output folder it writes.

#include "kinetune/toolbox/design/design_output.h"

#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>

#include <gtest/gtest.h>

#include "kinetune/solvers/registry.h"
#include "kinetune/toolbox/problem/open_loop_bound.h"
#include "kinetune/toolbox/io/plots.h"
#include "kinetune/toolbox/problem/tracking_metrics.h"
#include "kinetune/toolbox/io/version.h"

namespace kinetune::toolbox {
namespace {

namespace fs = std::filesystem;

DesignConfig Tiny(const std::string& preset = "paper-circle-cfa-abc", std::int64_t budget = 300,
                  std::uint64_t seed = 1) {
  DesignConfig d = PresetDesign(preset);
  d.max_evaluations = budget;
  d.seed = seed;
  return d;
}

std::string Read(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

class DesignOutput : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() /
           ("kinetune-design-" +
            std::string(::testing::UnitTest::GetInstance()->current_test_info()->name()) + "-" +
            std::to_string(::getpid()));
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }
  // Entries of the test folder: a failed or finished write leaves no temporary sibling.
  std::vector<std::string> Entries() const {
    std::vector<std::string> names;
    for (const auto& e : fs::directory_iterator(dir_)) names.push_back(e.path().filename());
    std::sort(names.begin(), names.end());
    return names;
  }
  fs::path dir_;
};

TEST(Design, RespectsTheBudgetAndReportsTheObjectiveItMinimised) {
  const DesignResult r = RunDesign(Tiny());
  ASSERT_TRUE(r.Ok()) << r.summary.message;
  EXPECT_EQ(r.summary.evaluations, 300);
  EXPECT_EQ(r.summary.termination, solvers::TerminationReason::kBudgetExhausted);
  // Independent re-evaluations of the best point: the problem again, and the metrics' rollout.
  EXPECT_EQ(r.J, r.summary.best_f);
  ASSERT_EQ(r.cases.size(), 1u);
  EXPECT_EQ(r.cases[0].metrics.J, r.J);
  EXPECT_EQ(r.cases[0].series.rows.size(), 126u);
  EXPECT_EQ(r.iteration_stage.front(), "cfa");
  EXPECT_EQ(std::get<double>(r.solver_options.at("max_evaluations")), 300.0);
  EXPECT_LT(r.J, r.summary.initial_f);
}

TEST(Design, SameSeedSameControllerDifferentSeedDifferent) {
  const DesignResult a = RunDesign(Tiny("paper-lemniscate-cfa-abc-kinetune", 400, 5));
  const DesignResult b = RunDesign(Tiny("paper-lemniscate-cfa-abc-kinetune", 400, 5));
  const DesignResult c = RunDesign(Tiny("paper-lemniscate-cfa-abc-kinetune", 400, 6));
  EXPECT_EQ(a.summary.best_x, b.summary.best_x);  // bit-identical
  EXPECT_EQ(a.J, b.J);
  EXPECT_NE(a.summary.best_x, c.summary.best_x);
  // The thread count changes nothing either.
  DesignConfig serial = Tiny("paper-lemniscate-cfa-abc-kinetune", 400, 5);
  serial.solver_options["parallel"] = false;
  EXPECT_EQ(RunDesign(serial).summary.best_x, a.summary.best_x);
}

TEST(Design, AStopFlagEndsTheRunWithItsBestSoFar) {
  std::atomic<bool> stop{true};  // as if SIGINT arrived at once
  DesignRunOptions options;
  options.stop_flag = &stop;
  const DesignResult r = RunDesign(Tiny("paper-circle-cfa-abc", 0), options);
  ASSERT_TRUE(r.Ok());
  EXPECT_TRUE(r.UserStopped());
  EXPECT_EQ(r.summary.iterations, 1);
  EXPECT_EQ(r.J, r.summary.best_f);
}

TEST(Design, SeveralCasesMinimiseTheWeightedMean) {
  DesignConfig d = Tiny("paper-circle-cfa-abc-kinetune", 200);
  d.cases.push_back({PresetCase("paper-lemniscate"), 3.0});
  const DesignResult r = RunDesign(d);
  ASSERT_TRUE(r.Ok());
  ASSERT_EQ(r.cases.size(), 2u);
  const double by_hand = (1.0 * r.cases[0].metrics.J + 3.0 * r.cases[1].metrics.J) / 4.0;
  EXPECT_NEAR(r.J, by_hand, 1e-15 * by_hand);
}

TEST(Design, ASuiteDesignNamesItsSuiteAndCaseCountNotEveryCase) {
  DesignConfig d = PresetDesign("general");
  ASSERT_TRUE(d.suite.has_value());
  ASSERT_EQ(d.cases.size(), 48u);
  const std::string label = "suite " + d.suite->name + " (48 cases)";
  EXPECT_EQ(MakeDesignProblem(d).Name(), label);
  // Perturbed copies are the same cases: the count stays the suite's.
  d.suite->perturbations.samples = 2;
  EXPECT_EQ(MakeDesignProblem(d).Name(), label);
  d.suite->perturbations = {};
  // A design of a few named cases keeps their names.
  DesignConfig two = Tiny();
  two.cases.push_back({PresetCase("paper-lemniscate"), 1.0});
  EXPECT_EQ(MakeDesignProblem(two).Name(), "paper-circle+paper-lemniscate");

  // The progress lines of a short run: the first names the suite, none is long. Four of the
  // cases, without the per-case Kanayama tuning, the receding horizon (an optimisation per
  // step in the results' rollouts), the validation cases and the bounds: a short run.
  d.cases.resize(4);
  for (WeightedCase& c : d.cases) c.config.controller.receding_horizon = {};
  d.suite->case_weights = "uniform";
  d.validation_cases.clear();
  d.max_evaluations = 40;
  std::ostringstream progress;
  DesignRunOptions options;
  options.progress = &progress;
  options.progress_interval_s = 0.0;
  options.open_loop_bound = false;
  const DesignResult r = RunDesign(d, options);
  ASSERT_TRUE(r.Ok()) << r.summary.message;
  const std::string short_label = "suite " + d.suite->name + " (4 cases)";
  EXPECT_EQ(r.summary.problem, short_label);
  std::istringstream lines(progress.str());
  std::string line;
  int count = 0;
  while (std::getline(lines, line)) {
    if (count++ == 0) {
      EXPECT_NE(line.find(" on " + short_label), std::string::npos) << line;
    }
    EXPECT_LT(line.size(), 200u) << line;
  }
  EXPECT_GE(count, 2);
}

bool HasGradientSolver() {
  const std::vector<std::string> names = solvers::SolverNames();
  return std::find(names.begin(), names.end(), "ceres") != names.end() ||
         std::find(names.begin(), names.end(), "ipopt") != names.end();
}

TEST(Design, ReportsEachCasesOpenLoopBound) {
  if (!HasGradientSolver()) GTEST_SKIP() << "built without Ceres and Ipopt";
  DesignConfig d = Tiny("paper-circle-cfa-abc", 300);
  d.cases.push_back({PresetCase("paper-lemniscate"), 3.0});
  const DesignResult r = RunDesign(d);
  ASSERT_TRUE(r.Ok());
  ASSERT_TRUE(r.open_loop_bound.has_value()) << r.cases[0].bound_note;
  for (const DesignCaseResult& c : r.cases) {
    ASSERT_TRUE(c.open_loop_bound.has_value()) << c.bound_note;
    // No controller beats the bound; a 300-evaluation design is far above it.
    EXPECT_LT(*c.open_loop_bound, c.metrics.J) << c.name;
    // The one-start bound is the 4-start multi-start's (independent starts in the box).
    OpenLoopBoundOptions o;
    o.starts = 4;
    const OpenLoopBound four = ComputeOpenLoopBound(c.config, o);
    EXPECT_NEAR(*c.open_loop_bound, four.J, 1e-3 * four.J) << c.name;
  }
  const double by_hand =
      (*r.cases[0].open_loop_bound + 3.0 * *r.cases[1].open_loop_bound) / 4.0;
  EXPECT_NEAR(*r.open_loop_bound, by_hand, 1e-15 * by_hand);

  DesignRunOptions without;
  without.open_loop_bound = false;
  const DesignResult n = RunDesign(Tiny(), without);
  EXPECT_FALSE(n.open_loop_bound.has_value());
  EXPECT_FALSE(n.cases[0].open_loop_bound.has_value());
}

TEST(Design, BoundsComputedSideBySideAreTheOnesComputedOneByOne) {
  if (!HasGradientSolver()) GTEST_SKIP() << "built without Ceres and Ipopt";
  DesignConfig d = Tiny("paper-circle-cfa-abc", 200);
  d.cases.push_back({PresetCase("paper-lemniscate"), 1.0});
  d.cases.push_back({PresetCase("paper-circle"), 2.0});
  DesignRunOptions serial;
  serial.bound_threads = 1;
  DesignRunOptions parallel;
  parallel.bound_threads = 3;
  const DesignResult a = RunDesign(d, serial);
  const DesignResult b = RunDesign(d, parallel);
  ASSERT_EQ(a.cases.size(), 3u);
  ASSERT_EQ(b.cases.size(), 3u);
  for (std::size_t i = 0; i < 3; ++i) {
    ASSERT_TRUE(a.cases[i].open_loop_bound.has_value()) << a.cases[i].bound_note;
    EXPECT_EQ(a.cases[i].open_loop_bound, b.cases[i].open_loop_bound) << i;
    EXPECT_EQ(a.cases[i].bound_note, b.cases[i].bound_note) << i;
  }
  EXPECT_EQ(a.open_loop_bound, b.open_loop_bound);
}

TEST(Design, KanayamaCaseWeightsAreTheInverseOfTheTunedLawsJ) {
  const std::vector<std::string> names = solvers::SolverNames();
  if (std::find(names.begin(), names.end(), "cfa_abc_then_ceres") == names.end()) {
    GTEST_SKIP() << "built without Ceres";
  }
  const nlohmann::json suite = {{"seed", 5},
                                {"counts", {{"circle", 1}, {"weave", 1}, {"straight", 1}}},
                                {"horizon_s", {20, 30}},
                                {"case_weights", "kanayama"}};
  DesignConfig d = ParseDesignConfig(
      {{"name", "weighted"}, {"suite", suite}, {"solver", {{"name", "cfa_abc"}}},
       {"seed", 1}, {"budget", 200}},
      "weighted.json");
  ASSERT_EQ(d.cases.size(), 3u);
  for (const WeightedCase& c : d.cases) EXPECT_EQ(c.weight, 1.0);  // set by the pipeline
  DesignConfig weighted = d;
  ApplySuiteCaseWeights(&weighted);
  // Each weight is 1 / J of Kanayama's law tuned on that case alone (3000 evaluations of
  // CFA-ABC then Ceres, seed 1), normalised to a mean of 1.
  std::vector<double> inverse;
  double total = 0;
  for (const WeightedCase& c : d.cases) {
    DesignConfig k;
    k.name = "k";
    CaseConfig kc = c.config;
    kc.controller = ControllerConfig{};
    kc.controller.kind = KanayamaKind{};
    kc.controller.Get<KanayamaKind>().gain_bound = 20.0;
    k.cases.push_back({kc, 1.0});
    k.solver = "cfa_abc_then_ceres";
    k.solver_options = {{"preset", std::string("kinetune")}};
    k.seed = 1;
    k.max_evaluations = 3000;
    DesignRunOptions no_bound;
    no_bound.open_loop_bound = false;
    inverse.push_back(1.0 / RunDesign(k, no_bound).J);
    total += inverse.back();
  }
  double mean = 0;
  for (std::size_t i = 0; i < 3; ++i) {
    EXPECT_NEAR(weighted.cases[i].weight, 3.0 * inverse[i] / total, 1e-12) << i;
    mean += weighted.cases[i].weight / 3.0;
  }
  EXPECT_NEAR(mean, 1.0, 1e-12);
  EXPECT_NE(weighted.cases[0].weight, weighted.cases[1].weight);
  // The design uses (and records) these weights; the config's JSON keeps the option.
  const DesignResult r = RunDesign(d);
  ASSERT_TRUE(r.Ok());
  for (std::size_t i = 0; i < 3; ++i) {
    EXPECT_EQ(r.cases[i].weight, weighted.cases[i].weight) << i;
    EXPECT_EQ(r.config.cases[i].weight, weighted.cases[i].weight) << i;
  }
  EXPECT_EQ(d.ToJson()["suite"]["case_weights"], "kanayama");
}

TEST(Design, PaperJOnlyForThePapersCases) {
  EXPECT_EQ(PaperJ(PresetCase("paper-circle")), 0.0063);
  EXPECT_EQ(PaperJ(PresetCase("paper-lemniscate")), 0.0066);
  CaseConfig changed = PresetCase("paper-circle");
  changed.integrator = "exact_zoh";
  EXPECT_EQ(PaperJ(changed), 0.0);
}

TEST_F(DesignOutput, WritesACompleteFolderThatReproducesTheDesign) {
  const DesignResult r = RunDesign(Tiny());
  const fs::path out = dir_ / "design";
  const DesignOutputSummary written = WriteDesignOutput(r, out.string());
  EXPECT_EQ(Entries(), std::vector<std::string>{"design"});
  for (const char* f : {"controller.json", "timeseries.csv", "history.csv", "report.md"}) {
    EXPECT_TRUE(fs::is_regular_file(out / f)) << f;
  }
  const auto c = nlohmann::json::parse(Read(out / "controller.json"));
  EXPECT_EQ(c["weights"].get<std::vector<double>>(), r.summary.best_x);  // exact round trip
  EXPECT_EQ(c["J"].get<double>(), r.J);
  EXPECT_EQ(c["metrics"]["J"].get<double>(), r.J);
  EXPECT_EQ(c["evaluations"], 300);
  EXPECT_EQ(c["seed"], 1);
  EXPECT_EQ(c["termination"], "budget_exhausted");
  EXPECT_EQ(c["solver"]["name"], "cfa_abc");
  EXPECT_EQ(c["solver"]["options"]["cfa.gamma"], 1.0);
  EXPECT_TRUE(c["solver"]["options"]["target_f"].is_null());  // -inf has no JSON spelling
  EXPECT_EQ(c["kinetune_version"], kinetune::kVersion);
  EXPECT_TRUE(c["wall_time_s"].is_number());
  // Re-simulating anywhere: the recorded case and weights give J again, bit for bit.
  const CaseConfig recorded = ParseCaseConfig(c["case"], "controller.json");
  EXPECT_EQ(recorded.ToJson(), PresetCase("paper-circle").ToJson());
  EXPECT_EQ(TrackingProblem(recorded).Evaluate(c["weights"].get<std::vector<double>>()), r.J);
  EXPECT_EQ(ParseDesignConfig(c["design_config"], "x").ToJson(), r.config.ToJson());

  // history.csv: the initial population and every iteration, best-so-far non-increasing.
  std::istringstream history(Read(out / "history.csv"));
  std::string line;
  std::getline(history, line);
  EXPECT_EQ(line, "iteration,stage,evaluations,best_f,elapsed_s");
  int rows = 0;
  double previous = INFINITY, last = 0;
  while (std::getline(history, line)) {
    std::istringstream fields(line);
    std::string it, stage, evals, best;
    std::getline(fields, it, ',');
    std::getline(fields, stage, ',');
    std::getline(fields, evals, ',');
    std::getline(fields, best, ',');
    EXPECT_EQ(std::stoi(it), rows);
    EXPECT_EQ(stage, "cfa");  // 300 evaluations end inside the CFA stage
    last = std::stod(best);
    EXPECT_LE(last, previous);
    previous = last;
    ++rows;
  }
  EXPECT_EQ(rows, static_cast<int>(r.summary.history.size()));
  EXPECT_EQ(last, r.J);

  const std::string csv = Read(out / "timeseries.csv");
  EXPECT_EQ(std::count(csv.begin(), csv.end(), '\n'), 1 + 126 + 1);  // header, N rows, q[N]

  const std::string report = Read(out / "report.md");
  EXPECT_NE(report.find("| J (eq. 38) | "), std::string::npos);
  EXPECT_NE(report.find(" 0.0063 |"), std::string::npos);  // the paper's value beside ours
  EXPECT_NE(report.find("| evaluations | 300 (budget 300) |"), std::string::npos);
  if (r.open_loop_bound) {
    EXPECT_NE(report.find("| gap to the bound, J / bound - 1 | +"), std::string::npos) << report;
    EXPECT_DOUBLE_EQ(c["open_loop_bound"].get<double>(), *r.open_loop_bound);
  } else {
    EXPECT_TRUE(c["open_loop_bound"].is_null());
  }
  EXPECT_NE(report.find("| cfa.gamma | 1 |"), std::string::npos);
  for (const std::string& f : written.files) EXPECT_TRUE(fs::exists(out / f)) << f;
}

TEST_F(DesignOutput, FiguresAreDrawnWhenGnuplotIsThere) {
  if (std::system("gnuplot --version > /dev/null 2>&1") != 0) GTEST_SKIP() << "no gnuplot";
  const DesignResult r = RunDesign(Tiny("paper-lemniscate-cfa-abc", 300));
  const fs::path out = dir_ / "design";
  const DesignOutputSummary written = WriteDesignOutput(r, out.string());
  EXPECT_TRUE(written.warnings.empty()) << written.warnings.front();
  const std::string report = Read(out / "report.md");
  for (const char* png : {"path.png", "pose.png", "errors.png", "wheels.png", "twist.png",
                          "convergence.png"}) {
    EXPECT_GT(fs::file_size(out / png), 1000u) << png;
    EXPECT_NE(report.find(std::string("](") + png + ")"), std::string::npos) << png;
    // A PNG file starts with its signature.
    EXPECT_EQ(Read(out / png).substr(1, 3), "PNG") << png;
  }
  EXPECT_FALSE(fs::exists(out / "gnuplot.log"));
}

TEST_F(DesignOutput, MissingGnuplotIsAWarningNotAFailure) {
  const DesignResult r = RunDesign(Tiny());
  DesignOutputOptions options;
  options.gnuplot = "/nonexistent/gnuplot";
  const DesignOutputSummary written = WriteDesignOutput(r, (dir_ / "d").string(), options);
  ASSERT_EQ(written.warnings.size(), 1u);
  EXPECT_NE(written.warnings[0].find("figures skipped"), std::string::npos);
  EXPECT_NE(Read(dir_ / "d/report.md").find("figures skipped"), std::string::npos);
  EXPECT_TRUE(fs::exists(dir_ / "d/controller.json"));
  EXPECT_FALSE(fs::exists(dir_ / "d/path.png"));
}

TEST_F(DesignOutput, NeverOverwritesWithoutForce) {
  const DesignResult first = RunDesign(Tiny("paper-circle-cfa-abc", 300, 1));
  const DesignResult second = RunDesign(Tiny("paper-circle-cfa-abc", 300, 2));
  DesignOutputOptions no_figures;
  no_figures.figures = false;
  const fs::path out = dir_ / "d";
  WriteDesignOutput(first, out.string(), no_figures);
  const std::string before = Read(out / "controller.json");
  try {
    WriteDesignOutput(second, out.string(), no_figures);
    FAIL() << "overwrote without force";
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("exists; choose another one or pass --force"),
              std::string::npos)
        << e.what();
  }
  EXPECT_EQ(Read(out / "controller.json"), before);
  EXPECT_EQ(Entries(), std::vector<std::string>{"d"});

  no_figures.force = true;
  WriteDesignOutput(second, out.string(), no_figures);
  const auto c = nlohmann::json::parse(Read(out / "controller.json"));
  EXPECT_EQ(c["seed"], 2);
  EXPECT_EQ(Entries(), std::vector<std::string>{"d"});  // the old folder is gone too

  // --force replaces design folders only, never an arbitrary one.
  fs::create_directories(dir_ / "notes");
  std::ofstream(dir_ / "notes/todo.txt") << "keep me";
  EXPECT_THROW(WriteDesignOutput(second, (dir_ / "notes").string(), no_figures), ConfigError);
  EXPECT_EQ(Read(dir_ / "notes/todo.txt"), "keep me");
}

TEST_F(DesignOutput, AFailedWriteLeavesNothingBehind) {
  const DesignResult r = RunDesign(Tiny());
  std::ofstream(dir_ / "file") << "x";
  EXPECT_THROW(WriteDesignOutput(r, (dir_ / "file/design").string()), ConfigError);
  EXPECT_EQ(Entries(), std::vector<std::string>{"file"});
  EXPECT_EQ(Read(dir_ / "file"), "x");
  // A regular file at the target itself is refused even with force.
  DesignOutputOptions force;
  force.force = true;
  EXPECT_THROW(WriteDesignOutput(r, (dir_ / "file").string(), force), ConfigError);
  EXPECT_EQ(Entries(), std::vector<std::string>{"file"});
}

TEST_F(DesignOutput, SeveralCasesGetOneTimeSeriesEach) {
  DesignConfig d = Tiny("paper-circle-cfa-abc-kinetune", 200);
  d.cases.push_back({PresetCase("paper-lemniscate"), 1.0});
  const DesignResult r = RunDesign(d);
  DesignOutputOptions no_figures;
  no_figures.figures = false;
  WriteDesignOutput(r, (dir_ / "d").string(), no_figures);
  EXPECT_TRUE(fs::exists(dir_ / "d/timeseries.csv"));
  EXPECT_TRUE(fs::exists(dir_ / "d/case2-timeseries.csv"));
  const auto c = nlohmann::json::parse(Read(dir_ / "d/controller.json"));
  ASSERT_EQ(c["cases"].size(), 2u);
  EXPECT_EQ(c["cases"][1]["name"], "paper-lemniscate");
  EXPECT_EQ(c["cases"][1]["metrics"]["J"].get<double>(), r.cases[1].metrics.J);
  EXPECT_FALSE(c.contains("case"));
}

TEST(Plots, ScriptDrawsEveryFigureFromTheCsvColumns) {
  PlotRequest request;
  request.cases = {{"paper-circle", "timeseries.csv", ""}, {"other", "t2.csv", "case2-"}};
  request.history_csv = "history.csv";
  request.stage_starts = {101};
  request.paper_J = 0.0063;
  std::vector<std::string> files, titles;
  const std::string gp = PlotScript(request, &files, &titles);
  EXPECT_EQ(files.size(), 11u);  // 5 per case and the convergence plot
  EXPECT_EQ(files.back(), "convergence.png");
  EXPECT_EQ(files[5], "case2-path.png");
  EXPECT_NE(gp.find("using 6:7"), std::string::npos);    // xr, yr
  EXPECT_NE(gp.find("using 2:15"), std::string::npos);   // VR(t)
  EXPECT_NE(gp.find("set logscale y"), std::string::npos);
  EXPECT_NE(gp.find("set arrow from 101"), std::string::npos);
  EXPECT_NE(gp.find("paper J = 0.0063"), std::string::npos);
}

}  // namespace
}  // namespace kinetune::toolbox
