// The continuous-time validation: how much of a controller's quality survives when
// the controller designed on the paper's forward-Euler model (eq. 17-19) drives the
// continuous-time unicycle (eq. 11-13) with its control held over each 0.5 s sample?
//
//   cvode_study [--results-dir DIR] [--seeds N] [--cvode-design-seeds M]
//               [--gradient-seeds G] [--cvode-gradient-seeds H] [--threads T] [--quick]
//
// Writes to DIR (default: the source tree's validation/results):
//   cvode-agreement.md       CVODE against the exact zero-order-hold arc (single samples and
//                            whole closed-loop rollouts).
//   cvode-headline.md        J_euler (the model) against J_cvode (the continuous robot) for the
//                            Kanayama baseline, CFA-ABC designs and gradient designs (CFA-ABC
//                            then Ceres, exact derivatives of the model designed on) made on the
//                            Euler model and on the continuous model, both paper cases; the
//                            designs' weights in cvode-designs/.
//   cvode-discretisation.md  Euler's error against CVODE as dt goes 0.5 .. 0.05 s (first order),
//                            with cvode-discretisation.png (log-log).
//   cvode-paths-*.png        pose trajectories under euler, exact_zoh and cvode (+ their CSV).
// Every file records the kinetune version, the command and the settings.

#include <CLI/CLI.hpp>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <limits>
#include <memory>
#include <numbers>
#include <random>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include "kinetune/models/cvode_integrator.h"
#include "kinetune/models/exact_zoh_integrator.h"
#include "kinetune/solvers/registry.h"
#include "kinetune/toolbox/config/loop_builder.h"
#include "kinetune/toolbox/io/version.h"
#include "kinetune/toolbox/problem/tracking_metrics.h"
#include "kinetune/toolbox/problem/tracking_problem.h"
#include "kinetune/toolbox/study/grid.h"
#include "kinetune/toolbox/study/grid_output.h"
#include "kinetune/toolbox/study/statistics.h"

namespace kinetune::validation {
namespace {

using models::ClosedLoop;
using models::CvodeIntegrator;
using models::CvodeOptions;
using models::Integrator;
using models::Pose;
using toolbox::CaseConfig;
using toolbox::TrackingProblem;

constexpr double kInf = std::numeric_limits<double>::infinity();
const std::vector<std::string> kCases = {"paper-circle", "paper-lemniscate"};
const std::vector<double> kKanayamaGains = {1.0, 4.0, 2.0};
// Four sampling periods from the paper's 0.5 s down to 0.05 s, then two finer ones to see the
// asymptotic regime.
const std::vector<double> kDts = {0.5, 0.25, 0.1, 0.05, 0.025, 0.01};
constexpr std::size_t kIssueDts = 4;

struct StudyOptions {
  std::string results_dir;
  int seeds = 5;               // CFA-ABC designs per case on euler and on exact_zoh
  int cvode_design_seeds = 3;  // CFA-ABC designs per case on cvode itself (~1 min each)
  int gradient_seeds = 3;      // CFA-ABC-then-Ceres designs per case on euler
  int cvode_gradient_seeds = 1;  // CFA-ABC-then-Ceres designs per case on cvode (minutes each)
  int threads = 1;  // designs in parallel (each serial inside: the designs do not depend on it)
  std::string gnuplot = "gnuplot";
  std::string command;
};

// ---------------------------------------------------------------------------------------------
// Formatting

std::string Num(double v, int significant = 4) {
  if (std::isinf(v)) return v > 0 ? "inf" : "-inf";
  if (std::isnan(v)) return "nan";
  char buffer[48];
  std::snprintf(buffer, sizeof buffer, "%.*g", significant, v);
  return buffer;
}

std::string Full(double v) {
  char buffer[48];
  std::snprintf(buffer, sizeof buffer, "%.17g", v);
  return buffer;
}

std::string Header(const std::string& title, const StudyOptions& o) {
  std::ostringstream md;
  md << "# " << title << "\n\n"
     << "- kinetune " << kinetune::kVersion << ", SUNDIALS CVODE 6.4\n"
     << "- command: `" << o.command << "`\n"
     << "- written by validation/cvode/cvode_study.cc; how to run: validation/cvode/README.md\n\n";
  return md.str();
}

std::string OptionsText(const CvodeOptions& o) {
  return "method " + o.method + ", rtol " + Num(o.rtol) + ", atol " + Num(o.atol) + ", max_steps " +
         std::to_string(o.max_steps) + ", max_order " +
         (o.max_order == 0 ? std::string("default") : std::to_string(o.max_order));
}

double Seconds(std::chrono::steady_clock::time_point since) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - since).count();
}

// ---------------------------------------------------------------------------------------------
// Integrators and rollouts

CvodeOptions TightCvode(const std::string& method = "adams") {
  CvodeOptions o;
  o.method = method;
  o.rtol = 1e-12;
  o.atol = 1e-14;
  return o;
}

// "euler", "exact_zoh", "cvode" (the registry's, default options) or "cvode_tight".
std::shared_ptr<const Integrator<double>> IntegratorNamed(const std::string& name) {
  if (name == "cvode_tight") return std::make_shared<CvodeIntegrator>(TightCvode());
  return models::MakeIntegrator<double>(name);
}

CaseConfig Case(const std::string& name, const std::string& controller) {
  CaseConfig c = toolbox::PresetCase(name);
  c.controller.kind = toolbox::ControllerKindNamed(controller);
  return c;
}

std::shared_ptr<const ClosedLoop<double>> Loop(const CaseConfig& c,
                                               std::shared_ptr<const Integrator<double>> i) {
  return toolbox::BuildClosedLoop<double>(c, nullptr, {.integrator = std::move(i)});
}

// q[0..N] of one rollout.
std::vector<Pose<double>> Poses(const ClosedLoop<double>& loop, const std::vector<double>& w) {
  std::vector<Pose<double>> poses;
  poses.reserve(loop.timing().horizon + 1);
  const Pose<double> last =
      loop.Run(std::span<const double>(w),
               [&poses](const models::StepRecord<double>& s) { poses.push_back(s.pose); });
  poses.push_back(last);
  return poses;
}

double MaxPositionGap(const std::vector<Pose<double>>& a, const std::vector<Pose<double>>& b) {
  double worst = 0;
  for (std::size_t k = 0; k < std::min(a.size(), b.size()); ++k) {
    const double gap = std::hypot(a[k].x - b[k].x, a[k].y - b[k].y);
    if (!std::isfinite(gap)) return kInf;
    worst = std::max(worst, gap);
  }
  return worst;
}

double MaxPoseGap(const std::vector<Pose<double>>& a, const std::vector<Pose<double>>& b) {
  double worst = 0;
  for (std::size_t k = 0; k < std::min(a.size(), b.size()); ++k) {
    const double gap = std::max(
        {std::abs(a[k].x - b[k].x), std::abs(a[k].y - b[k].y), std::abs(a[k].theta - b[k].theta)});
    if (!std::isfinite(gap)) return kInf;
    worst = std::max(worst, gap);
  }
  return worst;
}

double J(const CaseConfig& base, const std::string& integrator, const std::vector<double>& w) {
  CaseConfig c = base;
  c.integrator = integrator;
  return TrackingProblem(c).Evaluate(w);
}

// ---------------------------------------------------------------------------------------------
// Designs

// The design solvers: the derivative-free CFA-ABC (solver preset "kinetune"), and the gradient
// hybrid of validation/results/gradient-fits.md (the best gradient solver there): CFA-ABC at
// the paper's budget, then Ceres from its best point with the exact derivatives of the model
// designed on (on cvode: CVODES sensitivities).
const std::string kDerivativeFree = "cfa_abc";
const std::string kGradient = "cfa_abc_then_ceres";
constexpr double kCeresIterations = 300;  // as gradient-fits.md

struct Design {
  std::string case_name;
  std::string solver;       // kDerivativeFree or kGradient
  std::string designed_on;  // integrator the solver saw
  std::uint64_t seed = 0;
  std::vector<double> x;
  double best_f = kInf;
  std::int64_t evaluations = 0;
  double wall_s = 0;
  std::string termination;
  // Scores of x under each integrator (registry defaults).
  double j_euler = kInf, j_exact = kInf, j_cvode = kInf;
  double final_err_euler = kInf, final_err_cvode = kInf;  // |(ex, ey)| at k = N - 1
};

// A design run of the grid engine gets the run's seed and parallel = false besides these.
toolbox::SolverVariant DesignVariant(const std::string& solver) {
  if (solver == kGradient)
    return {solver, solver, {{"ceres.max_iterations", kCeresIterations}}, ""};
  return {solver, solver, {{"preset", std::string("kinetune")}}, ""};
}

std::string SolverLabel(const std::string& solver) {
  return solver == kGradient ? "CFA-ABC then Ceres" : "CFA-ABC";
}

void Score(Design* d) {
  const CaseConfig c = Case(d->case_name, "mlp");
  d->j_euler = J(c, "euler", d->x);
  d->j_exact = J(c, "exact_zoh", d->x);
  d->j_cvode = J(c, "cvode", d->x);
  CaseConfig ce = c;
  ce.integrator = "euler";
  d->final_err_euler =
      toolbox::ComputeMetrics(*toolbox::BuildClosedLoop<double>(ce), d->x).final_err_pos;
  CaseConfig cc = c;
  cc.integrator = "cvode";
  d->final_err_cvode =
      toolbox::ComputeMetrics(*toolbox::BuildClosedLoop<double>(cc), d->x).final_err_pos;
}

// Every design, case by case: CFA-ABC on euler, on exact_zoh and on cvode, then (with the
// Ceres adapter) CFA-ABC then Ceres on euler and on cvode; each scored as it finishes.
std::vector<Design> RunDesigns(const StudyOptions& o, bool gradient) {
  toolbox::Grid grid;
  grid.variants = {DesignVariant(kDerivativeFree), DesignVariant(kGradient)};
  std::vector<Design> designs;  // what each run is; filled in by its record
  std::vector<toolbox::GridRun> runs;
  auto add = [&](int variant, const std::string& case_name, const std::string& on, int seeds) {
    CaseConfig c = Case(case_name, "mlp");
    c.integrator = on;
    const auto problem = std::make_shared<const TrackingProblem>(c);
    if (variant == 1 && seeds > 0 && !problem->HasGradient()) {
      throw std::runtime_error(case_name + " on " + on + " has no gradient: " +
                               problem->GradientUnsupportedReason());
    }
    grid.problems.push_back({case_name + " on " + on, problem});
    for (int s = 1; s <= seeds; ++s) {
      runs.push_back({variant, static_cast<int>(grid.problems.size()) - 1,
                      static_cast<std::uint64_t>(s)});
      Design d;
      d.case_name = case_name;
      d.solver = grid.variants[variant].solver;
      d.designed_on = on;
      d.seed = static_cast<std::uint64_t>(s);
      designs.push_back(d);
    }
  };
  for (const std::string& case_name : kCases) {
    add(0, case_name, "euler", o.seeds);
    add(0, case_name, "exact_zoh", o.seeds);
    add(0, case_name, "cvode", o.cvode_design_seeds);
    if (!gradient) continue;
    add(1, case_name, "euler", o.gradient_seeds);
    add(1, case_name, "cvode", o.cvode_gradient_seeds);
  }
  toolbox::GridOptions options{.threads = o.threads};
  options.on_record = [&](std::size_t i, const toolbox::GridRecord& r) {
    Design& d = designs[i];
    if (!r.ok) throw std::runtime_error("design failed: " + r.termination + ": " + r.message);
    d.x = r.best_x;
    d.best_f = r.best_f;
    d.evaluations = r.evaluations;
    d.wall_s = r.wall_time_s;
    d.termination = r.termination;
    Score(&d);
    std::fprintf(stderr, "  %s design %s on %-9s seed %llu: J %.5g (%lld evaluations, %.1f s)\n",
                 d.solver.c_str(), d.case_name.c_str(), d.designed_on.c_str(),
                 static_cast<unsigned long long>(d.seed), d.best_f,
                 static_cast<long long>(d.evaluations), d.wall_s);
  };
  toolbox::RunGrid(grid, runs, options);
  return designs;
}

// Every option of the design solver as built (the preset spelled out), so that a rerun after
// the preset changed is seen to be a different experiment.
std::string SolverSettings(const std::string& solver_name) {
  const toolbox::SolverVariant variant = DesignVariant(solver_name);
  const auto solver = toolbox::MakeRunSolver(variant, 1);
  solvers::OptionMap given_options = variant.options;
  given_options["seed"] = 1.0;
  given_options["parallel"] = false;
  std::ostringstream md;
  std::string given;
  for (const auto& [key, value] : given_options) {
    given += (given.empty() ? "" : ", ") + key + ": " +
             (key == "seed" ? std::string("<seed>") : solvers::FormatOptionValue(value));
  }
  md << "Solver `" << solver_name << "` as built from {" << given << "}; every option:\n\n```\n";
  for (const auto& [key, value] : solver->GetOptions()) {
    if (key == "seed") continue;
    md << key << " = " << solvers::FormatOptionValue(value) << "\n";
  }
  md << "```\n";
  return md.str();
}

bool GradientDesignsAvailable() {
#ifdef KINETUNE_CVODE_STUDY_WITH_CERES
  return true;
#else
  return false;
#endif
}

std::string WeightsText(const Design& d) {
  std::ostringstream os;
  os << "# " << d.solver << " (seed " << d.seed << ") design of " << d.case_name
     << " on integrator " << d.designed_on << "; J = " << Full(d.best_f) << "; kinetune "
     << kinetune::kVersion << "\n";
  for (double v : d.x) os << Full(v) << "\n";
  return os.str();
}

std::string Spread(std::vector<double> v) {
  if (v.empty()) return "-";
  std::sort(v.begin(), v.end());
  if (v.size() == 1) return Num(v[0]);
  return Num(toolbox::Median(v)) + " [" + Num(v.front()) + ", " + Num(v.back()) + "]";
}

// ---------------------------------------------------------------------------------------------
// Plots (gnuplot on a generated script; a missing gnuplot is a warning, not an error)

// Runs gnuplot on `script` in the results folder; PNGs are drawn to "<name>.tmp" and renamed,
// so a figure is never half-written. Returns a warning ("" when every PNG exists).
std::string RunGnuplot(const StudyOptions& o, const toolbox::ResultsFolder& out,
                       const std::string& script_name, const std::string& script,
                       const std::vector<std::string>& pngs) {
  out.Write(script_name, script);
  const std::string command = "cd '" + o.results_dir + "' && " + o.gnuplot + " '" + script_name +
                              "' 2> '" + script_name + ".log'";
  const int status = std::system(command.c_str());
  std::string warning;
  if (status != 0) {
    warning = "gnuplot failed (status " + std::to_string(status) + "); see " + script_name + ".log";
  } else {
    std::error_code ignored;
    std::filesystem::remove(std::filesystem::path(o.results_dir) / (script_name + ".log"), ignored);
  }
  for (const std::string& png : pngs) {
    const auto dir = std::filesystem::path(o.results_dir);
    std::error_code ec;
    std::filesystem::rename(dir / (png + ".tmp"), dir / png, ec);
    if (ec) warning += (warning.empty() ? "" : "; ") + png + " not drawn";
  }
  if (!warning.empty()) std::fprintf(stderr, "warning: %s\n", warning.c_str());
  return warning;
}

std::string GnuplotPreamble() {
  return "# kinetune " + std::string(kinetune::kVersion) +
         " (validation/cvode/cvode_study.cc); run in this folder: gnuplot <this file>\n"
         "set datafile separator comma\n"
         "if (strstrt(GPVAL_TERMINALS, 'pngcairo') > 0) {\n"
         "  set terminal pngcairo size 1100,800 enhanced font 'Sans,10' linewidth 1.4\n"
         "} else {\n"
         "  set terminal png size 1100,800\n"
         "}\n"
         "set grid\nset key box opaque\n";
}

// CSV of the reference and the three rollouts (columns: t, xr, yr, thr, then x, y, theta for
// euler, exact_zoh, cvode).
std::string PathsCsv(const CaseConfig& c, const std::vector<std::vector<Pose<double>>>& runs) {
  const auto reference = toolbox::SampleCaseReference(c);
  std::ostringstream csv;
  // theta_ref is shifted by a multiple of 2 pi onto the branch of the robot's (integrated,
  // never wrapped) heading, so that the curves can be compared by eye; J wraps the error.
  csv << "t,x_ref,y_ref,theta_ref_on_robot_branch,x_euler,y_euler,theta_euler,x_exact_zoh,"
         "y_exact_zoh,theta_exact_zoh,x_cvode,y_cvode,theta_cvode\n";
  for (int k = 0; k <= c.timing.horizon; ++k) {
    csv << Full(k * c.timing.dt_s);
    if (k < static_cast<int>(reference->size())) {
      const auto& r = (*reference)[k].pose;
      const double robot = runs.back()[k].theta;
      const double turns = std::round((robot - r.theta) / (2 * std::numbers::pi));
      const double theta = std::isfinite(turns) ? r.theta + 2 * std::numbers::pi * turns : r.theta;
      csv << "," << Full(r.x) << "," << Full(r.y) << "," << Full(theta);
    } else {
      csv << ",,,";
    }
    for (const auto& run : runs) {
      const Pose<double>& q = run[k];
      csv << "," << Full(q.x) << "," << Full(q.y) << "," << Full(q.theta);
    }
    csv << "\n";
  }
  return csv.str();
}

struct PathFigure {
  std::string csv;
  std::string png;
  std::string title;
};

std::string PathsScript(const std::vector<PathFigure>& figures) {
  std::ostringstream gp;
  gp << GnuplotPreamble();
  for (const PathFigure& f : figures) {
    const std::string d = "'" + f.csv + "'";
    gp << "\nset output '" << f.png << ".tmp'\n"
       << "set multiplot layout 2,2 title \"" << f.title << "\"\n"
       << "set size ratio -1\nset xlabel 'x (m)'\nset ylabel 'y (m)'\nset title 'path'\n"
       << "set key below horizontal\n"
       << "plot " << d << " skip 1 u 2:3 w l lw 2 dt 2 lc 'black' t 'reference', " << d
       << " skip 1 u 5:6 w l lc 'red' t 'euler (paper model)', " << d
       << " skip 1 u 8:9 w l lc 'blue' t 'exact ZOH arc', " << d
       << " skip 1 u 11:12 w l dt 3 lc 'dark-green' t 'cvode'\n"
       << "set size noratio\nset xlabel 't (s)'\n";
    const char* names[3] = {"x (m)", "y (m)", "theta (rad)"};
    for (int i = 0; i < 3; ++i) {
      gp << "set ylabel '" << names[i] << "'\nset title '" << names[i] << " against time'\n"
         << "plot " << d << " skip 1 u 1:" << 2 + i << " w l lw 2 dt 2 lc 'black' t 'reference', "
         << d << " skip 1 u 1:" << 5 + i << " w l lc 'red' t 'euler', " << d
         << " skip 1 u 1:" << 8 + i << " w l lc 'blue' t 'exact ZOH', " << d
         << " skip 1 u 1:" << 11 + i << " w l dt 3 lc 'dark-green' t 'cvode'\n";
    }
    gp << "unset multiplot\n";
  }
  return gp.str();
}

// ---------------------------------------------------------------------------------------------
// (1) Agreement: CVODE against the exact zero-order-hold arc

// The arc in its textbook form, in long double (independent of ExactZohIntegrator).
Pose<double> TextbookArc(const Pose<double>& q, double v, double omega, double dt) {
  if (omega == 0.0)
    return {q.x + v * dt * std::cos(q.theta), q.y + v * dt * std::sin(q.theta), q.theta};
  const long double th0 = q.theta;
  const long double th1 = th0 + static_cast<long double>(omega) * dt;
  const long double r = static_cast<long double>(v) / omega;
  return {static_cast<double>(q.x + r * (std::sin(th1) - std::sin(th0))),
          static_cast<double>(q.y - r * (std::cos(th1) - std::cos(th0))), static_cast<double>(th1)};
}

std::string AgreementSection(const std::vector<Design>& euler_designs) {
  std::ostringstream md;
  md << "## Single samples\n\n"
     << "10,000 random samples: x, y in [-5, 5] m, theta in [-10, 10] rad, V in [-0.6, 0.6] m/s, "
        "Omega in [-3, 3] rad/s, dt in [0.05, 0.5] s (seed 2024). Error: largest |x|, |y| or "
        "|theta| difference to the textbook arc x + V/Omega (sin theta' - sin theta), ... "
        "evaluated in long double.\n\n"
     << "| CVODE options | max error | CVODE steps per sample | failures |\n|---|---|---|---|\n";
  double worst_tight_sample = 0;
  for (const CvodeOptions& o :
       {TightCvode("adams"), TightCvode("bdf"), CvodeOptions{}, CvodeOptions{.method = "bdf"}}) {
    const CvodeIntegrator cvode(o);
    std::mt19937_64 rng(2024);
    std::uniform_real_distribution<double> unit(-1, 1);
    double worst = 0;
    for (int i = 0; i < 10000; ++i) {
      const Pose<double> q{5 * unit(rng), 5 * unit(rng), 10 * unit(rng)};
      const double v = 0.6 * unit(rng), omega = 3 * unit(rng);
      const double dt = 0.05 + 0.45 * (0.5 + 0.5 * unit(rng));
      const Pose<double> got = cvode.Advance(q, {v, omega}, dt);
      const Pose<double> exact = TextbookArc(q, v, omega, dt);
      worst = std::max({worst, std::abs(got.x - exact.x), std::abs(got.y - exact.y),
                        std::abs(got.theta - exact.theta)});
    }
    const auto stats = cvode.Stats();
    if (o.rtol == 1e-12) worst_tight_sample = std::max(worst_tight_sample, worst);
    md << "| " << OptionsText(o) << " | " << Num(worst, 3) << " | "
       << Num(static_cast<double>(stats.steps) / static_cast<double>(stats.advances), 3) << " | "
       << stats.failures << " |\n";
  }
  md << "\n## Whole closed-loop rollouts\n\n"
     << "Largest |x|, |y| or |theta| difference over q[0..N] between the rollout with CVODE and "
        "the rollout with the exact arc (ExactZohIntegrator), same controller. \"MLP 0.2 w\" is "
        "the reference data's test vector w[i] = 0.5 sin(0.37 i + 0.1) scaled by 0.2; \"MLP "
        "(Euler design)\" the seed-1 CFA-ABC design on the Euler model of that case.\n\n"
     << "| case | controller | CVODE adams rtol 1e-12 | CVODE bdf rtol 1e-12 | CVODE default "
        "(adams rtol 1e-10) | J_cvode(default) - J_exact_zoh |\n"
     << "|---|---|---|---|---|---|\n";
  double worst_tight_rollout = 0;
  double worst_relative_j = 0;
  for (const std::string& case_name : kCases) {
    struct Row {
      std::string label, controller;
      std::vector<double> w;
    };
    std::vector<Row> rows = {{"Kanayama (1, 4, 2)", "kanayama", kKanayamaGains}};
    std::vector<double> scaled(189);
    for (int i = 0; i < 189; ++i) scaled[i] = 0.2 * 0.5 * std::sin(0.37 * i + 0.1);
    rows.push_back({"MLP 0.2 w", "mlp", scaled});
    for (const Design& d : euler_designs) {
      if (d.case_name == case_name && d.seed == 1)
        rows.push_back({"MLP (Euler design)", "mlp", d.x});
    }
    for (const Row& row : rows) {
      const CaseConfig c = Case(case_name, row.controller);
      const auto exact =
          Poses(*Loop(c, std::make_shared<models::ExactZohIntegrator<double>>()), row.w);
      md << "| " << case_name << " | " << row.label;
      for (const CvodeOptions& o : {TightCvode("adams"), TightCvode("bdf"), CvodeOptions{}}) {
        const double gap =
            MaxPoseGap(Poses(*Loop(c, std::make_shared<CvodeIntegrator>(o)), row.w), exact);
        if (o.rtol == 1e-12) worst_tight_rollout = std::max(worst_tight_rollout, gap);
        md << " | " << Num(gap, 3);
      }
      const double j_cvode = J(c, "cvode", row.w), j_exact = J(c, "exact_zoh", row.w);
      worst_relative_j = std::max(worst_relative_j, std::abs(j_cvode - j_exact) / j_exact);
      md << " | " << Num(j_cvode - j_exact, 3) << " |\n";
    }
  }
  const bool pass = worst_tight_sample < 1e-8 && worst_tight_rollout < 1e-8;
  md << "\n## Pass rule (pose error below 1e-8 at tight tolerance)\n\n"
     << "- largest single-sample error at rtol 1e-12: " << Num(worst_tight_sample, 3) << "\n"
     << "- largest whole-rollout pose difference at rtol 1e-12: " << Num(worst_tight_rollout, 3)
     << "\n- largest |J_cvode - J_exact_zoh| / J_exact_zoh with the registry's default cvode: "
     << Num(worst_relative_j, 3) << "\n\n**" << (pass ? "PASS" : "FAIL") << "**\n";
  return md.str();
}

// ---------------------------------------------------------------------------------------------
// (2) Discretisation study: Euler against CVODE as dt shrinks, horizon fixed in seconds

struct DtPoint {
  double dt = 0;
  int horizon = 0;
  double max_pos_gap = kInf;  // max_k |p_euler[k] - p_cvode[k]|
  double final_pos_gap = kInf;
  double j_euler = kInf, j_cvode = kInf;
};

struct DtSeries {
  std::string case_name, label, controller, key;
  std::vector<DtPoint> points;
  double slope = std::numeric_limits<double>::quiet_NaN();       // log-log fit, dt = 0.5 .. 0.05
  double fine_slope = std::numeric_limits<double>::quiet_NaN();  // dt = 0.05, 0.025, 0.01
};

// Least-squares slope of log(max_pos_gap) against log(dt) over points [first, last).
double LogLogSlope(const std::vector<DtPoint>& all, std::size_t first, std::size_t last) {
  double sx = 0, sy = 0, sxx = 0, sxy = 0;
  int n = 0;
  for (std::size_t i = first; i < std::min(last, all.size()); ++i) {
    const DtPoint& p = all[i];
    if (!(p.max_pos_gap > 0) || !std::isfinite(p.max_pos_gap)) continue;
    const double x = std::log(p.dt), y = std::log(p.max_pos_gap);
    sx += x;
    sy += y;
    sxx += x * x;
    sxy += x * y;
    ++n;
  }
  if (n < 2) return std::numeric_limits<double>::quiet_NaN();
  return (n * sxy - sx * sy) / (n * sxx - sx * sx);
}

DtSeries StudyDt(const std::string& case_name, const std::string& label,
                 const std::string& controller, const std::vector<double>& w) {
  DtSeries s;
  s.case_name = case_name;
  s.label = label;
  s.controller = controller;
  const CaseConfig base = Case(case_name, controller);
  const double horizon_s = base.timing.dt_s * base.timing.horizon;
  for (double dt : kDts) {
    CaseConfig c = base;
    c.timing.dt_s = dt;
    c.timing.horizon = static_cast<int>(std::lround(horizon_s / dt));
    DtPoint p;
    p.dt = dt;
    p.horizon = c.timing.horizon;
    const auto euler = Poses(*Loop(c, std::make_shared<models::EulerIntegrator<double>>()), w);
    const auto cvode = Poses(*Loop(c, std::make_shared<CvodeIntegrator>(TightCvode())), w);
    p.max_pos_gap = MaxPositionGap(euler, cvode);
    p.final_pos_gap = std::hypot(euler.back().x - cvode.back().x, euler.back().y - cvode.back().y);
    c.integrator = "euler";
    p.j_euler = TrackingProblem(c).Evaluate(w);
    c.integrator = "cvode";
    p.j_cvode = TrackingProblem(c).Evaluate(w);
    s.points.push_back(p);
  }
  s.slope = LogLogSlope(s.points, 0, kIssueDts);
  s.fine_slope = LogLogSlope(s.points, kIssueDts - 1, s.points.size());
  return s;
}

std::string DiscretisationSection(const std::vector<DtSeries>& series, const StudyOptions& o,
                                  const toolbox::ResultsFolder& out,
                                  std::string* warning) {
  std::ostringstream md;
  md << "For a fixed controller, the closed loop is run at dt = 0.5, 0.25, 0.1 and 0.05 s with "
        "the horizon fixed in seconds (63 s circle, 50 s lemniscate: N = T / dt) and the "
        "reference lead fixed at one sample, once with the paper's Euler update and once with "
        "CVODE (adams, rtol 1e-12, atol 1e-14) as the continuous robot. The error is the largest "
        "position gap max_k |p_euler[k] - p_cvode[k]| over the horizon; the fitted slope is the "
        "least-squares slope of log(error) against log(dt) over the four periods 0.5 .. "
        "0.05 s (1 = first order); dt = 0.025 and 0.01 s are added to see the asymptotic "
        "regime (\"fine slope\": fit over 0.05, 0.025, 0.01 s). Controllers: Kanayama (1, 4, 2), "
        "and the seed-1 CFA-ABC MLP designed on the "
        "Euler model at dt = 0.5 s (the same weights at every dt).\n\n"
     << "| case | controller | dt (s) | N | max position gap (m) | final position gap (m) | local "
        "slope | J_euler | J_cvode |\n"
     << "|---|---|---|---|---|---|---|---|---|\n";
  for (const DtSeries& s : series) {
    for (std::size_t i = 0; i < s.points.size(); ++i) {
      const DtPoint& p = s.points[i];
      std::string local = "-";
      if (i > 0) {
        const DtPoint& q = s.points[i - 1];
        local = Num(std::log(q.max_pos_gap / p.max_pos_gap) / std::log(q.dt / p.dt), 3);
      }
      md << "| " << s.case_name << " | " << s.label << " | " << Num(p.dt) << " | " << p.horizon
         << " | " << Num(p.max_pos_gap, 3) << " | " << Num(p.final_pos_gap, 3) << " | " << local
         << " | " << Num(p.j_euler) << " | " << Num(p.j_cvode) << " |\n";
    }
  }
  md << "\n| case | controller | fitted slope, dt 0.5 .. 0.05 s | first order there (slope in "
        "[0.8, 1.2]) | fine slope, dt 0.05 .. 0.01 s |\n"
     << "|---|---|---|---|---|\n";
  for (const DtSeries& s : series) {
    const bool first_order = s.slope >= 0.8 && s.slope <= 1.2;
    md << "| " << s.case_name << " | " << s.label << " | " << Num(s.slope, 3) << " | "
       << (first_order ? "yes" : "**no**") << " | " << Num(s.fine_slope, 3) << " |\n";
  }

  // The log-log figure.
  std::ostringstream csv;
  csv << "dt";
  for (const DtSeries& s : series) csv << "," << s.key;
  csv << "\n";
  for (std::size_t i = 0; i < kDts.size(); ++i) {
    csv << Full(kDts[i]);
    for (const DtSeries& s : series) csv << "," << Full(s.points[i].max_pos_gap);
    csv << "\n";
  }
  out.Write("cvode-discretisation.csv", csv.str());
  std::ostringstream gp;
  gp << GnuplotPreamble() << "set output 'cvode-discretisation.png.tmp'\n"
     << "set logscale xy\nset xlabel 'dt (s)'\nset ylabel 'max_k |p_{euler}[k] - p_{cvode}[k]| "
        "(m)'\n"
     << "set title \"Euler's error against the continuous robot (CVODE), closed loop, horizon "
        "fixed in seconds\"\nset key left top\nset xrange [0.04:0.6]\n"
     << "first = " << Full(series.front().points.front().max_pos_gap) << "\n"
     << "plot ";
  for (std::size_t j = 0; j < series.size(); ++j) {
    gp << "'cvode-discretisation.csv' skip 1 u 1:" << j + 2 << " w lp pt " << 5 + 2 * j << " t '"
       << series[j].case_name << ", " << series[j].label << " (slope " << Num(series[j].slope, 3)
       << ", fine " << Num(series[j].fine_slope, 3) << ")', ";
  }
  gp << "first * x / 0.5 w l dt 2 lc 'black' t 'slope 1'\n";
  *warning = RunGnuplot(o, out, "cvode-discretisation.gp", gp.str(), {"cvode-discretisation.png"});
  md << "\n![Euler's closed-loop error against dt](cvode-discretisation.png)\n";
  return md.str();
}

// ---------------------------------------------------------------------------------------------

int Run(const StudyOptions& o) {
  const auto start = std::chrono::steady_clock::now();
  const toolbox::ResultsFolder out(o.results_dir, &std::cerr);
  std::fprintf(stderr, "designs (CFA-ABC, preset kinetune; CFA-ABC then Ceres; each serial, %d "
               "at a time)\n", o.threads);
  const bool gradient = GradientDesignsAvailable();
  const std::vector<Design> designs = RunDesigns(o, gradient);
  std::filesystem::create_directories(std::filesystem::path(o.results_dir) / "cvode-designs");
  for (const Design& d : designs) {
    out.Write("cvode-designs/" + d.case_name + "-on-" + d.designed_on +
              (d.solver == kGradient ? "-gradient" : "") + "-seed" + std::to_string(d.seed) +
              ".txt",
          WeightsText(d));
  }
  const double design_s = Seconds(start);
  // The CFA-ABC Euler designs: the agreement and discretisation studies' MLP.
  std::vector<Design> euler_designs;
  for (const Design& d : designs) {
    if (d.designed_on == "euler" && d.solver == kDerivativeFree) euler_designs.push_back(d);
  }

  // ---- agreement
  std::fprintf(stderr, "agreement\n");
  out.Write("cvode-agreement.md",
        Header("CVODE against the exact zero-order-hold arc", o) + AgreementSection(euler_designs));

  // ---- headline
  std::fprintf(stderr, "headline\n");
  std::ostringstream md;
  md << Header("Designed on the paper's Euler model, driving the continuous robot", o)
     << "A controller designed on the paper's discrete model (forward Euler, eq. 17-19, dt = "
        "0.5 s) scores J_euler in that model and J_cvode on the continuous-time unicycle (eq. "
        "11-13) driven by the same sampled controller with its wheel speeds held over each "
        "sample (zero-order hold), integrated by CVODE (registry \"cvode\": "
     << OptionsText(CvodeOptions{})
     << "). J_exact_zoh is the same continuous robot solved in "
        "closed form; it matches J_cvode to integration tolerance. J is eq. 38 (preset reading: "
        "1/(2N) sum of squared global errors, heading wrapped).\n\n"
     << "Designs: CFA-ABC, solver preset \"kinetune\" (23,000 evaluations), serial, seeds 1.."
     << o.seeds << " on euler and on exact_zoh, seeds 1.." << o.cvode_design_seeds
     << " on cvode; and CFA-ABC then Ceres (`" << kGradient
     << "`: CFA-ABC at the paper's budget, then Ceres with the exact derivatives of the model "
        "designed on, at most "
     << kCeresIterations
     << " iterations; on cvode the derivatives come from CVODES forward sensitivities), seeds "
        "1.."
     << o.gradient_seeds << " on euler and 1.." << o.cvode_gradient_seeds << " on cvode"
     << (gradient ? "" : " (**not run**: this build has no Ceres adapter)")
     << ". \"Designed on exact_zoh / cvode\" is designing on the continuous model (both "
        "are exact for the continuous robot under ZOH). Entries are median [min, max] over the "
        "seeds; every design is listed below and its weights are in cvode-designs/.\n\n";
  // The headline in words, per case: the best solver's designs on the model and on the robot.
  md << "## Headline\n\n";
  for (const std::string& case_name : kCases) {
    for (const std::string& solver_name : {kGradient, kDerivativeFree}) {
      for (const std::string on : {"euler", "cvode"}) {
        std::vector<double> je, jc;
        for (const Design& d : designs) {
          if (d.case_name != case_name || d.designed_on != on || d.solver != solver_name) continue;
          je.push_back(d.j_euler);
          jc.push_back(d.j_cvode);
        }
        if (je.empty()) continue;
        md << "- " << case_name << ": a controller designed on "
           << (on == std::string("euler") ? "the paper's Euler model"
                                          : "the continuous model (cvode)")
           << " by " << SolverLabel(solver_name) << " (median of " << je.size()
           << (je.size() == 1 ? " design" : " designs")
           << ") scores J_euler = " << Num(toolbox::Median(je))
           << " in the model and J_cvode = " << Num(toolbox::Median(jc))
           << " on the continuous robot (ratio "
           << Num(toolbox::Median(jc) / toolbox::Median(je), 3) << ").\n";
      }
    }
  }
  md << "\n";
  for (const std::string& case_name : kCases) {
    md << "## " << case_name << "\n\n"
       << "| controller | designed on | designs | J_euler (model) | J_cvode (continuous robot) | "
          "J_cvode / J_euler | final position error, model (m) | final position error, continuous "
          "robot (m) |\n"
       << "|---|---|---|---|---|---|---|---|\n";
    {
      const CaseConfig c = Case(case_name, "kanayama");
      const double je = J(c, "euler", kKanayamaGains), jc = J(c, "cvode", kKanayamaGains);
      CaseConfig ce = c, cc = c;
      ce.integrator = "euler";
      cc.integrator = "cvode";
      const double err_e =
          toolbox::ComputeMetrics(*toolbox::BuildClosedLoop<double>(ce), kKanayamaGains)
              .final_err_pos;
      const double err_c =
          toolbox::ComputeMetrics(*toolbox::BuildClosedLoop<double>(cc), kKanayamaGains)
              .final_err_pos;
      md << "| Kanayama (1, 4, 2) | - (fixed gains) | 1 | " << Num(je) << " | " << Num(jc) << " | "
         << Num(jc / je, 3) << " | " << Num(err_e, 3) << " | " << Num(err_c, 3) << " |\n";
    }
    for (const std::string& solver_name : {kDerivativeFree, kGradient}) {
      for (const std::string on : {"euler", "exact_zoh", "cvode"}) {
        std::vector<double> je, jc, ratio, err_e, err_c;
        for (const Design& d : designs) {
          if (d.case_name != case_name || d.designed_on != on || d.solver != solver_name) continue;
          je.push_back(d.j_euler);
          jc.push_back(d.j_cvode);
          ratio.push_back(d.j_cvode / d.j_euler);
          err_e.push_back(d.final_err_euler);
          err_c.push_back(d.final_err_cvode);
        }
        if (je.empty()) continue;
        md << "| MLP, " << SolverLabel(solver_name) << " | " << on << " | " << je.size() << " | "
           << Spread(je) << " | " << Spread(jc) << " | " << Spread(ratio) << " | " << Spread(err_e)
           << " | " << Spread(err_c) << " |\n";
      }
    }
    md << "\n";
  }
  md << "## Every design\n\n"
     << "| case | solver | designed on | seed | solver's best J | evaluations | wall (s) | "
        "termination | J_euler | J_exact_zoh | J_cvode | J_cvode - J_exact_zoh |\n"
     << "|---|---|---|---|---|---|---|---|---|---|---|---|\n";
  for (const Design& d : designs) {
    md << "| " << d.case_name << " | " << d.solver << " | " << d.designed_on << " | " << d.seed
       << " | " << Num(d.best_f, 5) << " | " << d.evaluations << " | " << Num(d.wall_s, 3) << " | "
       << d.termination << " | " << Num(d.j_euler, 5) << " | " << Num(d.j_exact, 5) << " | "
       << Num(d.j_cvode, 5) << " | " << Num(d.j_cvode - d.j_exact, 2) << " |\n";
  }

  // Trajectory figures: Kanayama, the seed-1 Euler design, the seed-1 continuous design.
  std::vector<PathFigure> figures;
  for (const std::string& case_name : kCases) {
    struct Pick {
      std::string tag, title, controller;
      std::vector<double> w;
    };
    std::vector<Pick> picks = {{"kanayama", "Kanayama (1, 4, 2)", "kanayama", kKanayamaGains}};
    for (const Design& d : designs) {
      if (d.case_name == case_name && d.seed == 1 && d.solver == kDerivativeFree &&
          d.designed_on != "cvode") {
        picks.push_back({"mlp-on-" + d.designed_on,
                         "MLP designed on " + d.designed_on + " (CFA-ABC seed 1)", "mlp", d.x});
      }
      if (d.case_name == case_name && d.seed == 1 && d.solver == kGradient) {
        picks.push_back({"mlp-gradient-on-" + d.designed_on,
                         "MLP designed on " + d.designed_on + " (CFA-ABC then Ceres seed 1)",
                         "mlp", d.x});
      }
    }
    for (const Pick& p : picks) {
      const CaseConfig c = Case(case_name, p.controller);
      std::vector<std::vector<Pose<double>>> runs;
      for (const std::string integrator : {"euler", "exact_zoh", "cvode"}) {
        runs.push_back(Poses(*Loop(c, IntegratorNamed(integrator)), p.w));
      }
      const std::string stem = "cvode-paths-" + case_name + "-" + p.tag;
      out.Write(stem + ".csv", PathsCsv(c, runs));
      // gnuplot's enhanced text reads "_" as a subscript: names are escaped.
      std::string label;
      for (char ch : p.title) label += ch == '_' ? std::string("\\\\_") : std::string(1, ch);
      char title[256];
      std::snprintf(title, sizeof title, "%s, %s: J_{euler} = %s, J_{cvode} = %s",
                    case_name.c_str(), label.c_str(), Num(J(c, "euler", p.w)).c_str(),
                    Num(J(c, "cvode", p.w)).c_str());
      figures.push_back({stem + ".csv", stem + ".png", title});
    }
  }
  std::vector<std::string> pngs;
  for (const PathFigure& f : figures) pngs.push_back(f.png);
  const std::string paths_warning =
      RunGnuplot(o, out, "cvode-paths.gp", PathsScript(figures), pngs);
  md << "\n## Trajectories\n\nThe robot under the three integrators (red: the paper's Euler "
        "model the controller sees in design; blue and green: the continuous robot, closed form "
        "and CVODE, on top of each other).\n\n";
  for (const PathFigure& f : figures) md << "![" << f.png << "](" << f.png << ")\n\n";
  if (!paths_warning.empty()) md << "Figures: " << paths_warning << "\n\n";
  md << "## Settings\n\n"
     << SolverSettings(kDerivativeFree) << "\n"
     << (gradient ? SolverSettings(kGradient)
                  : std::string("(no Ceres adapter: no gradient designs)\n"))
     << "\nCVODE of the designs on cvode and of J_cvode: " << OptionsText(CvodeOptions{})
     << ".\n\nDesign time " << Num(design_s, 3) << " s in all.\n";
  out.Write("cvode-headline.md", md.str());

  // ---- discretisation study
  std::fprintf(stderr, "discretisation study\n");
  std::vector<DtSeries> series;
  for (const std::string& case_name : kCases) {
    DtSeries k = StudyDt(case_name, "Kanayama (1, 4, 2)", "kanayama", kKanayamaGains);
    k.key = case_name + "-kanayama";
    series.push_back(k);
    for (const Design& d : euler_designs) {
      if (d.case_name == case_name && d.seed == 1) {
        DtSeries m = StudyDt(case_name, "MLP (Euler design, seed 1)", "mlp", d.x);
        m.key = case_name + "-mlp";
        series.push_back(m);
      }
    }
  }
  std::string warning;
  const std::string body = DiscretisationSection(series, o, out, &warning);
  out.Write("cvode-discretisation.md",
        Header("Discretisation study: the paper's Euler update against the continuous robot", o) +
            body + (warning.empty() ? "" : "\nFigure: " + warning + "\n"));
  std::fprintf(stderr, "done in %.1f s\n", Seconds(start));
  return 0;
}

}  // namespace
}  // namespace kinetune::validation

int main(int argc, char** argv) {
  kinetune::validation::StudyOptions o;
  o.results_dir = KINETUNE_CVODE_RESULTS_DIR;
  CLI::App app{"The continuous-time validation (CVODE against the paper's Euler model)"};
  app.add_option("--results-dir", o.results_dir, "where the results go")->capture_default_str();
  app.add_option("--seeds", o.seeds, "CFA-ABC designs per case on euler and on exact_zoh")
      ->check(CLI::Range(1, 100))
      ->capture_default_str();
  app.add_option("--cvode-design-seeds", o.cvode_design_seeds,
                 "CFA-ABC designs per case on cvode itself (about a minute each)")
      ->check(CLI::Range(0, 100))
      ->capture_default_str();
  app.add_option("--gnuplot", o.gnuplot, "gnuplot program")->capture_default_str();
  bool quick = false;
  app.add_option("--gradient-seeds", o.gradient_seeds,
                 "CFA-ABC-then-Ceres designs per case on euler")
      ->check(CLI::Range(0, 100))
      ->capture_default_str();
  app.add_option("--cvode-gradient-seeds", o.cvode_gradient_seeds,
                 "CFA-ABC-then-Ceres designs per case on cvode (several minutes each)")
      ->check(CLI::Range(0, 100))
      ->capture_default_str();
  app.add_option("--threads", o.threads,
                 "designs in parallel (each serial inside: the designs do not depend on it)")
      ->check(CLI::Range(1, 1024))
      ->capture_default_str();
  app.add_flag("--quick", quick, "smoke run: 1 seed, no design on cvode");
  CLI11_PARSE(app, argc, argv);
  if (quick) {
    o.seeds = 1;
    o.cvode_design_seeds = 0;
    o.gradient_seeds = 1;
    o.cvode_gradient_seeds = 0;
  }
  for (int i = 0; i < argc; ++i) o.command += (i ? " " : "") + std::string(argv[i]);
  try {
    return kinetune::validation::Run(o);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "cvode_study: %s\n", e.what());
    return 1;
  }
}
