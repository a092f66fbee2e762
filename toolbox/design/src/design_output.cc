#include "kinetune/toolbox/design/design_output.h"

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <sstream>
#include <stdexcept>

#include "kinetune/solvers/option_table.h"
#include "kinetune/toolbox/io/atomic_file.h"
#include "kinetune/toolbox/io/plots.h"
#include "kinetune/toolbox/io/staged_folder.h"
#include "kinetune/toolbox/io/version.h"

namespace kinetune::toolbox {

namespace fs = std::filesystem;

namespace {

// What the design minimised, for the report's result table.
std::string ObjectiveLabel(const DesignConfig& config) {
  if (config.suite && config.suite->perturbations.Any()) {
    const SuitePerturbations& p = config.suite->perturbations;
    return "robust design: the mean over " + std::to_string(p.samples) +
           " perturbed copies of every case (seed " + std::to_string(p.seed) +
           ") of J plus the cases' effort and wheel-rate terms; J above is the cases' own";
  }
  if (HasRecedingHorizon(config)) {
    return "what the solver minimised: J plus the cases' effort and wheel-rate terms, of the "
           "controller without its receding horizon";
  }
  return "J plus the cases' effort and wheel-rate terms";
}

nlohmann::json Num(double v) { return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(); }

nlohmann::json OptionJson(const solvers::OptionValue& value) {
  if (const double* d = std::get_if<double>(&value)) return Num(*d);
  return std::visit([](const auto& v) { return nlohmann::json(v); }, value);
}

std::string Fixed(double v, const char* format = "%.6g") {
  if (!std::isfinite(v)) return std::isnan(v) ? "nan" : (v > 0 ? "inf" : "-inf");
  char buffer[64];
  std::snprintf(buffer, sizeof buffer, format, v);
  return buffer;
}

// J / bound - 1 as a signed percentage: "+0.8%".
std::string Gap(double J, double bound) {
  char text[32];
  std::snprintf(text, sizeof text, "%+.1f%%", 100.0 * (J / bound - 1.0));
  return text;
}

// A design folder is known by its controller.json.
const FolderKind kDesignFolder{"design", {"controller.json"}};

std::vector<int> StageStarts(const DesignResult& result) {
  std::vector<int> starts;
  const auto& stages = result.iteration_stage;
  for (std::size_t i = 2; i < stages.size(); ++i) {
    if (!stages[i].empty() && stages[i] != stages[i - 1]) starts.push_back(static_cast<int>(i));
  }
  return starts;
}

// Whole numbers (population sizes, budgets) as integers, not "2e+01".
std::string OptionText(const solvers::OptionValue& value) {
  if (const double* d = std::get_if<double>(&value)) {
    if (std::isfinite(*d) && std::floor(*d) == *d && std::abs(*d) < 1e15) {
      return std::to_string(static_cast<long long>(*d));
    }
    return Fixed(*d, "%.10g");
  }
  return solvers::FormatOptionValue(value);
}

}  // namespace

double PaperJ(const CaseConfig& config) {
  // Only the paper's case exactly (integrator included: the paper integrates by Euler).
  if (config.name == "paper-circle" && config.ToJson() == PresetCase("paper-circle").ToJson()) {
    return 0.0063;
  }
  if (config.name == "paper-lemniscate" &&
      config.ToJson() == PresetCase("paper-lemniscate").ToJson()) {
    return 0.0066;
  }
  return 0.0;
}

nlohmann::json MetricsJson(const TrackingMetrics& m) {
  nlohmann::json j;
  j["J"] = Num(m.J);
  j["mse_ex"] = Num(m.mse_ex);
  j["mse_ey"] = Num(m.mse_ey);
  j["mse_eth"] = Num(m.mse_eth);
  j["max_pos_err"] = Num(m.max_pos_err);
  j["final_err_pos"] = Num(m.final_err_pos);
  j["effort_mean_sq_wheel"] = Num(m.effort_mean_sq_wheel);
  j["max_wheel_speed"] = Num(m.max_wheel_speed);
  j["mean_linear_speed"] = Num(m.mean_linear_speed);
  j["max_wheel_acceleration"] = Num(m.max_wheel_acceleration);
  j["wheel_rate_rms"] = Num(m.wheel_rate_rms);
  j["max_commanded_wheel_speed"] = Num(m.max_commanded_wheel_speed);
  j["objective"] = Num(m.objective);
  j["q_final"] = {Num(m.q_final.x), Num(m.q_final.y), Num(m.q_final.theta)};
  return j;
}

nlohmann::json ControllerJson(const DesignResult& result) {
  const solvers::Summary& s = result.summary;
  nlohmann::json j;
  j["kinetune_version"] = kinetune::kVersion;
  j["design"] = result.config.name;
  j["controller"] = result.cases.empty() ? "" : result.cases.front().config.controller.type();
  j["dimension"] = s.best_x.size();
  // Written with the shortest representation that reads back to the same double, so that
  // `kinetune evaluate --weights controller.json` reproduces J bit for bit.
  j["weights"] = s.best_x;
  j["J"] = Num(result.J);
  j["objective"] = Num(result.objective);
  j["open_loop_bound"] =
      result.open_loop_bound ? Num(*result.open_loop_bound) : nlohmann::json(nullptr);
  if (result.plant_J) {
    // The plant's judgement beside the model's: `kinetune evaluate --weights controller.json
    // --plant NAME` reproduces each case's J.
    nlohmann::json cases = nlohmann::json::array();
    for (const DesignCaseResult& c : result.cases) {
      cases.push_back({{"name", c.name},
                       {"J", Num(c.plant->J)},
                       {"torque_saturated_fraction", Num(c.plant->torque_saturated_fraction)},
                       {"max_slip_mps", Num(c.plant->max_slip_mps)},
                       {"physics_ok", c.plant->ok}});
    }
    j["plant"] = {{"name", result.plant_name},
                  {"config", result.plant_config},
                  {"J", Num(*result.plant_J)},
                  {"cases", cases}};
  }
  if (result.cases.size() == 1) {
    j["metrics"] = MetricsJson(result.cases.front().metrics);
    j["case"] = result.cases.front().config.ToJson();
  } else {
    j["cases"] = nlohmann::json::array();
    for (const DesignCaseResult& c : result.cases) {
      j["cases"].push_back({{"name", c.name},
                            {"weight", c.weight},
                            {"metrics", MetricsJson(c.metrics)},
                            {"open_loop_bound", c.open_loop_bound ? Num(*c.open_loop_bound)
                                                                  : nlohmann::json(nullptr)},
                            {"config", c.config.ToJson()}});
    }
  }
  if (!result.validation.empty()) {
    j["validation_J"] = Num(result.validation_J);
    j["validation"] = nlohmann::json::array();
    for (const DesignCaseResult& c : result.validation) {
      j["validation"].push_back({{"name", c.name},
                                 {"metrics", MetricsJson(c.metrics)},
                                 {"config", c.config.ToJson()}});
      if (c.plant) {
        j["validation"].back()["plant"] = {
            {"J", Num(c.plant->J)},
            {"torque_saturated_fraction", Num(c.plant->torque_saturated_fraction)},
            {"max_slip_mps", Num(c.plant->max_slip_mps)},
            {"physics_ok", c.plant->ok}};
      }
    }
  }
  nlohmann::json options = nlohmann::json::object();
  for (const auto& [key, value] : result.solver_options) options[key] = OptionJson(value);
  j["solver"] = {{"name", s.solver}, {"options", options}};
  j["seed"] = s.seed;
  j["evaluations"] = s.evaluations;
  j["max_evaluations"] = s.max_evaluations;
  j["iterations"] = s.iterations;
  j["initial_J"] = Num(s.initial_f);
  j["termination"] = std::string(solvers::TerminationReasonName(s.termination));
  j["termination_message"] = s.message;
  j["threads"] = s.threads;
  j["wall_time_s"] = s.wall_time_s;
  j["design_config"] = result.config.ToJson();
  return j;
}

std::string HistoryCsv(const DesignResult& result) {
  std::string out = "iteration,stage,evaluations,best_f,elapsed_s\n";
  char line[256];
  for (const solvers::HistoryRecord& h : result.summary.history) {
    const std::string stage =
        h.iteration >= 0 && static_cast<std::size_t>(h.iteration) < result.iteration_stage.size()
            ? result.iteration_stage[h.iteration]
            : result.summary.solver;
    std::snprintf(line, sizeof line, "%d,%s,%lld,%.17g,%.6f\n", h.iteration, stage.c_str(),
                  static_cast<long long>(h.evaluations), h.best_f, h.elapsed_s);
    out += line;
  }
  return out;
}

std::string ReportMarkdown(const DesignResult& result, const std::vector<std::string>& figures,
                           const std::vector<std::string>& figure_titles,
                           const std::vector<std::string>& warnings) {
  const solvers::Summary& s = result.summary;
  std::ostringstream md;
  md << "# Design `" << result.config.name << "`\n\n"
     << "kinetune " << kinetune::kVersion << ". Objective: J of paper eq. 38 read as a mean, "
     << "J = 1/(2N) sum_k (ex^2 + ey^2 + eth^2) (paper-preset section 5).";
  if (result.cases.size() > 1) md << " Several cases: J is their weighted mean.";
  md << "\n\n";
  if (!warnings.empty()) {
    md << "## Warnings\n\n";
    for (const std::string& w : warnings) md << "- " << w << "\n";
    md << "\n";
  }
  if (result.UserStopped()) {
    md << "**Interrupted by the user** after " << s.evaluations
       << " evaluations: the controller below is the best found until then.\n\n";
  }
  md << "## Result\n\n| | this design |\n|---|---|\n"
     << (result.objective != result.J ? "| J (eq. 38, tracking error) | " : "| J (objective) | ")
     << Fixed(result.J) << " |\n"
     << (result.objective != result.J ? "| objective (" + ObjectiveLabel(result.config) + ") | " +
                                            Fixed(result.objective) + " |\n"
                                      : std::string())
     << "| J of the initial population's best | " << Fixed(s.initial_f) << " |\n"
     << "| solver | `" << s.solver << "` |\n"
     << "| seed | " << s.seed << " |\n"
     << "| evaluations | " << s.evaluations
     << (s.max_evaluations > 0 ? " (budget " + std::to_string(s.max_evaluations) + ")" : "")
     << " |\n"
     << "| iterations | " << s.iterations << " |\n"
     << "| termination | " << solvers::TerminationReasonName(s.termination)
     << (s.message.empty() ? "" : ": " + s.message) << " |\n"
     << "| wall time | " << Fixed(s.wall_time_s, "%.3f") << " s on " << s.threads
     << " thread(s) |\n";
  if (result.open_loop_bound) {
    md << "| open-loop bound" << (result.cases.size() > 1 ? " (weighted mean of the cases')" : "")
       << " | " << Fixed(*result.open_loop_bound) << " |\n"
       << "| gap to the bound, J / bound - 1 | " << Gap(result.J, *result.open_loop_bound)
       << " |\n";
  }
  if (result.plant_J) {
    md << "| J on the plant `" << result.plant_name << "`"
       << (result.cases.size() > 1 ? " (weighted mean of the cases')" : "") << " | "
       << Fixed(*result.plant_J) << " (" << Gap(*result.plant_J, result.J)
       << " against the model) |\n";
  }
  if (!result.validation.empty()) {
    md << "| validation J (mean of " << result.validation.size()
       << " cases never optimised over) | " << Fixed(result.validation_J) << " |\n";
  }
  md << "\n";
  if (result.open_loop_bound) {
    md << "The open-loop bound is J minimised over the wheel-speed sequence itself: no "
          "controller started from the same initial pose can score lower, so the gap is what "
          "any better controller or optimiser could still gain.\n\n";
  }

  for (const DesignCaseResult& c : result.cases) {
    const TrackingMetrics& m = c.metrics;
    const double paper = PaperJ(c.config);
    md << "## Case `" << c.name << "`" << (result.cases.size() > 1 ? " (weight " +
                                              Fixed(c.weight) + ")" : "")
       << "\n\n";
    if (paper > 0) {
      md << "This is the paper's case study " << (c.name == "paper-circle" ? "1" : "2")
         << "; the paper reports only J (after 100 CFA + 100 ABC iterations).\n\n";
    } else if (c.name == "paper-circle" || c.name == "paper-lemniscate") {
      md << "Derived from the paper's case but changed (e.g. the integrator): the paper's J is "
            "not comparable and not shown.\n\n";
    }
    const std::string none = paper > 0 ? " — |" : "";
    md << "| metric | this design |" << (paper > 0 ? " paper |" : "") << "\n"
       << "|---|---|" << (paper > 0 ? "---|" : "") << "\n"
       << "| J (eq. 38) | " << Fixed(m.J) << " |" << (paper > 0 ? " " + Fixed(paper) + " |" : "")
       << "\n"
       << "| mean ex^2 (m^2) | " << Fixed(m.mse_ex) << " |" << none << "\n"
       << "| mean ey^2 (m^2) | " << Fixed(m.mse_ey) << " |" << none << "\n"
       << "| mean eth^2 (rad^2) | " << Fixed(m.mse_eth) << " |" << none << "\n"
       << "| max position error (m) | " << Fixed(m.max_pos_err) << " |" << none << "\n"
       << "| position error at k = N-1 (m) | " << Fixed(m.final_err_pos) << " |" << none << "\n"
       << "| control effort, mean VR^2 + VL^2 (m^2/s^2) | " << Fixed(m.effort_mean_sq_wheel) << " |"
       << none << "\n"
       << "| largest wheel speed (m/s) | " << Fixed(m.max_wheel_speed) << " |" << none << "\n"
       << "| largest wheel acceleration (m/s^2) | " << Fixed(m.max_wheel_acceleration) << " |"
       << none << "\n"
       << "| wheel-speed rate RMS, step to step (m/s) | " << Fixed(m.wheel_rate_rms) << " |" << none
       << "\n"
       << "| mean linear speed (m/s) | " << Fixed(m.mean_linear_speed) << " |" << none << "\n"
       << "| open-loop bound | "
       << (c.open_loop_bound
               ? Fixed(*c.open_loop_bound) + " (gap " + Gap(m.J, *c.open_loop_bound) + ")"
               : std::string("-"))
       << " |" << none << "\n";
    if (c.plant) {
      md << "| J on the plant `" << result.plant_name << "` | " << Fixed(c.plant->J) << " ("
         << Gap(c.plant->J, m.J) << ")" << (c.plant->ok ? "" : ", the physics failed") << " |"
         << none << "\n"
         << "| plant: share of physics steps at the torque limit | "
         << Fixed(c.plant->torque_saturated_fraction) << " |" << none << "\n"
         << "| plant: largest wheel slip (m/s) | " << Fixed(c.plant->max_slip_mps) << " |"
         << none << "\n";
    }
    md << "\nCase: integrator `" << c.config.integrator << "`, dt = "
       << Fixed(c.config.timing.dt_s) << " s, N = " << c.config.timing.horizon
       << " samples, reference lead " << c.config.timing.reference_lead << ", controller `"
       << c.config.controller.type() << "` (full config in controller.json).";
    if (!c.bound_note.empty()) md << " Open-loop bound: " << c.bound_note << ".";
    md << "\n\n";
  }

  if (!result.validation.empty()) {
    md << "## Validation cases\n\nThe designed controller on cases the solver never saw "
          "(the config's validation suite), beside the training cases above: training J "
       << Fixed(result.J) << ", validation J " << Fixed(result.validation_J)
       << " (means).\n\n| case | J | max wheel speed (m/s) | wheel-speed rate RMS (m/s) |"
       << (result.plant_J ? " J on the plant `" + result.plant_name + "` |" : "")
       << "\n|---|---:|---:|---:|" << (result.plant_J ? "---:|" : "") << "\n";
    for (const DesignCaseResult& c : result.validation) {
      md << "| " << c.name << " | " << Fixed(c.metrics.J) << " | "
         << Fixed(c.metrics.max_wheel_speed) << " | " << Fixed(c.metrics.wheel_rate_rms)
         << " |";
      if (c.plant) {
        md << " " << Fixed(c.plant->J) << (c.plant->ok ? "" : " (the physics failed)") << " |";
      }
      md << "\n";
    }
    md << "\n";
  }

  md << "## Solver settings\n\n| option | value |\n|---|---|\n";
  for (const auto& [key, value] : result.solver_options) {
    md << "| " << key << " | " << OptionText(value) << " |\n";
  }
  md << "\n";

  if (!figures.empty()) {
    md << "## Figures\n\n";
    for (std::size_t i = 0; i < figures.size(); ++i) {
      md << "### " << figure_titles[i] << "\n\n![" << figure_titles[i] << "](" << figures[i]
         << ")\n\n";
    }
  }
  md << "## Files\n\n"
     << "- `controller.json`: the weights (flat, preset layout), J, metrics, case and solver "
        "config\n"
     << "- `timeseries.csv`: the rollout of the designed controller\n"
     << "- `history.csv`: best-so-far J at every iteration\n\n"
     << "Re-evaluate: `kinetune evaluate --weights controller.json` (reproduces J exactly).\n";
  return md.str();
}

void CheckOutputFolder(const std::string& folder, bool force) {
  CheckReplaceableFolder(folder, force, kDesignFolder);
}

DesignOutputSummary WriteDesignOutput(const DesignResult& result, const std::string& folder,
                                      const DesignOutputOptions& options) {
  constexpr std::size_t kMaxCasesWithFigures = 4;
  if (!result.Ok()) {
    throw std::invalid_argument("WriteDesignOutput: the design produced no controller (" +
                                result.summary.message + ")");
  }
  StagedFolder staged(folder, options.force, kDesignFolder);
  const fs::path temp(staged.path());
  DesignOutputSummary out;
  out.folder = staged.target();
  auto write = [&](const std::string& name, const std::string& content) {
    WriteFileAtomically((temp / name).string(), content);
    out.files.push_back(name);
  };
  write("controller.json", ControllerJson(result).dump(2) + "\n");
  PlotRequest plots;
  plots.folder = temp.string();
  plots.gnuplot = options.gnuplot;
  for (std::size_t i = 0; i < result.cases.size(); ++i) {
    const DesignCaseResult& c = result.cases[i];
    const std::string prefix = i == 0 ? "" : "case" + std::to_string(i + 1) + "-";
    write(prefix + "timeseries.csv", ToCsv(c.series, c.config.timing.dt_s));
    // A suite's dozens of cases would make hundreds of figures: the first few are drawn, every
    // case keeps its time series.
    if (i < kMaxCasesWithFigures) {
      plots.cases.push_back({c.name, prefix + "timeseries.csv", prefix});
    }
  }
  write("history.csv", HistoryCsv(result));
  plots.history_csv = "history.csv";
  plots.stage_starts = StageStarts(result);
  if (result.cases.size() == 1) plots.paper_J = PaperJ(result.cases.front().config);

  PlotResult figures;
  if (options.figures) {
    figures = WritePlots(plots);
    out.files.push_back(plots.script_name);
    out.files.insert(out.files.end(), figures.files.begin(), figures.files.end());
    if (!figures.warning.empty()) out.warnings.push_back(figures.warning);
    if (fs::exists(temp / "gnuplot.log")) out.files.push_back("gnuplot.log");
  }
  std::vector<std::string> notes = out.warnings;
  if (!options.figures) notes.push_back("figures not drawn (not requested)");
  write("report.md", ReportMarkdown(result, figures.files, figures.titles, notes));

  staged.Commit();
  return out;
}

}  // namespace kinetune::toolbox
