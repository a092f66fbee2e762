#pragma once
// Reference baselines for the equal-evaluation comparison of validation/equal_evaluations.cc:
// textbook differential evolution (DE/rand/1/bin, Storn & Price, J. Global Optim. 11, 1997)
// global-best particle swarm with constriction (Clerc & Kennedy, IEEE TEC 6, 2002) and a
// real-coded GA (SBX and polynomial mutation, Deb). The
// issue quotes the medians such methods reach at 44,000 evaluations; these let the repository
// measure them instead of taking them on trust. They live in validation/, not in solvers/, and
// are added to the solver registry ("de", "pso", "ga") by RegisterBaselines().

#include <memory>
#include <string>

#include "kinetune/solvers/option_table.h"
#include "kinetune/solvers/solver.h"

namespace kinetune::validation {

struct DeOptions : solvers::SolverOptions {
  int population_size = 40;  ///< NP.
  double f = 0.5;            ///< Differential weight F.
  double cr = 0.9;           ///< Crossover rate CR.
  static const solvers::OptionTable<DeOptions>& Table();
  bool IsValid(std::string* why) const;
};

/// DE/rand/1/bin: v = x_r1 + F (x_r2 - x_r3), binomial crossover with rate CR (one coordinate
/// always from v), clipped to the box, greedy selection (ties replace). Generation-synchronous.
class DeSolver final : public solvers::Solver {
 public:
  explicit DeSolver(DeOptions options = {}) : options_(std::move(options)) {}
  std::string Name() const override { return "de"; }
  bool IsValid(std::string* why) const override { return options_.IsValid(why); }
  solvers::OptionMap GetOptions() const override;
  const solvers::SolverOptions& common_options() const override { return options_; }
  std::unique_ptr<solvers::Solver> Clone() const override {
    return std::make_unique<DeSolver>(*this);
  }

 protected:
  void Run(solvers::SolverContext& context) const override;

 private:
  DeOptions options_;
};

struct PsoOptions : solvers::SolverOptions {
  int population_size = 40;
  double inertia = 0.7298;    ///< Constriction chi (Clerc & Kennedy).
  double c1 = 1.49618;        ///< Cognitive coefficient (chi * 2.05).
  double c2 = 1.49618;        ///< Social coefficient.
  double vmax_fraction = 0.5; ///< |v_m| <= vmax_fraction * (upper_m - lower_m).
  static const solvers::OptionTable<PsoOptions>& Table();
  bool IsValid(std::string* why) const;
};

/// Global-best PSO: v = w v + c1 u1 (p_i - x) + c2 u2 (g - x), x += v, clipped to the box
/// (the velocity component is zeroed where a bound was hit). Synchronous update.
class PsoSolver final : public solvers::Solver {
 public:
  explicit PsoSolver(PsoOptions options = {}) : options_(std::move(options)) {}
  std::string Name() const override { return "pso"; }
  bool IsValid(std::string* why) const override { return options_.IsValid(why); }
  solvers::OptionMap GetOptions() const override;
  const solvers::SolverOptions& common_options() const override { return options_; }
  std::unique_ptr<solvers::Solver> Clone() const override {
    return std::make_unique<PsoSolver>(*this);
  }

 protected:
  void Run(solvers::SolverContext& context) const override;

 private:
  PsoOptions options_;
};

struct GaOptions : solvers::SolverOptions {
  int population_size = 40;
  int tournament = 2;              ///< Tournament size of parent selection.
  double crossover_rate = 0.9;     ///< Probability that a pair is recombined (SBX).
  double sbx_eta = 15.0;           ///< SBX distribution index.
  double mutation_eta = 20.0;      ///< Polynomial-mutation distribution index.
  double mutation_rate = 0.0;      ///< Per coordinate; 0 = 1 / dimension.
  int elites = 2;                  ///< Best individuals copied unchanged.
  static const solvers::OptionTable<GaOptions>& Table();
  bool IsValid(std::string* why) const;
};

/// Real-coded generational GA (Deb & Agrawal 1995; Deb & Goyal 1996): binary tournaments,
/// simulated binary crossover, polynomial mutation, clipped to the box, `elites` best kept.
class GaSolver final : public solvers::Solver {
 public:
  explicit GaSolver(GaOptions options = {}) : options_(std::move(options)) {}
  std::string Name() const override { return "ga"; }
  bool IsValid(std::string* why) const override { return options_.IsValid(why); }
  solvers::OptionMap GetOptions() const override;
  const solvers::SolverOptions& common_options() const override { return options_; }
  std::unique_ptr<solvers::Solver> Clone() const override {
    return std::make_unique<GaSolver>(*this);
  }

 protected:
  void Run(solvers::SolverContext& context) const override;

 private:
  GaOptions options_;
};

/// Adds "de", "pso" and "ga" to the solver registry (idempotent).
void RegisterBaselines();

}  // namespace kinetune::validation
