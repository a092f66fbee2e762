#include "kinetune/solvers/firefly.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>
#include <vector>

namespace kinetune::solvers {

FireflyOptions FireflyOptions::Paper() { return FireflyOptions{}; }

FireflyOptions FireflyOptions::PaperCfa() {
  FireflyOptions o;
  o.no_brighter_move = NoBrighterMove::kCrossoverBest;
  return o;
}

FireflyOptions FireflyOptions::Kinetune() {
  FireflyOptions o;
  o.distance = FireflyDistance::kNormalized;
  o.step_scale = FireflyStepScale::kBoxWidth;
  // With r^2 in [0, 1], gamma = 10 keeps attraction local (beta ~ 0.2 between random points)
  // instead of collapsing the swarm; measured on Sphere/Rastrigin n = 10 (ERRATA-solvers.md).
  o.gamma = 10.0;
  o.alpha = 0.2;
  o.alpha_schedule = AlphaSchedule::kAnnealed;
  o.alpha_final = 1e-4;
  o.evaluation = FireflyEvaluation::kPerGeneration;
  return o;
}

FireflyOptions FireflyOptions::KinetuneCfa() {
  FireflyOptions o = Kinetune();
  o.no_brighter_move = NoBrighterMove::kCrossoverMate;
  return o;
}

const OptionTable<FireflyOptions>& FireflyOptions::Table() {
  using O = FireflyOptions;
  static const OptionTable<O> table = [] {
    OptionTable<O> t;
    AppendSolverOptionFields(&t);
    t.push_back(IntegerField<O>(
        "population_size", [](auto& o) -> auto& { return o.population_size; }, Rule::AtLeast(2),
        "number of fireflies S (Table 3: 20)"));
    t.push_back(RealField<O>("beta0", [](auto& o) -> auto& { return o.beta0; }, Rule::AtLeast(0),
                             "attraction at r = 0 (eq. 28)"));
    t.push_back(RealField<O>("beta_min", [](auto& o) -> auto& { return o.beta_min; },
                             Rule::AtLeast(0), "floor of the attraction"));
    t.push_back(RealField<O>("gamma", [](auto& o) -> auto& { return o.gamma; },
                             Rule::GreaterThan(0), "light absorption coefficient (eq. 28)"));
    t.push_back(RealField<O>("alpha", [](auto& o) -> auto& { return o.alpha; }, Rule::AtLeast(0),
                             "random step alpha1 of eq. 31"));
    t.push_back(EnumField<O, AlphaSchedule>(
        "alpha_schedule", [](auto& o) -> auto& { return o.alpha_schedule; },
        {{"constant", AlphaSchedule::kConstant},
         {"geometric", AlphaSchedule::kGeometric},
         {"annealed", AlphaSchedule::kAnnealed}},
        "how alpha changes with the iteration"));
    t.push_back(RealField<O>("alpha_decay", [](auto& o) -> auto& { return o.alpha_decay; },
                             Rule::OpenClosed(0, 1), "alpha factor per iteration (geometric)"));
    t.push_back(RealField<O>("alpha_final", [](auto& o) -> auto& { return o.alpha_final; },
                             Rule::GreaterThan(0), "alpha at the end of the budget (annealed)"));
    t.push_back(EnumField<O, FireflyDistance>(
        "distance", [](auto& o) -> auto& { return o.distance; },
        {{"euclidean", FireflyDistance::kEuclidean},
         {"normalized", FireflyDistance::kNormalized}},
        "distance r of eq. 29"));
    t.push_back(EnumField<O, FireflyStepScale>(
        "step_scale", [](auto& o) -> auto& { return o.step_scale; },
        {{"absolute", FireflyStepScale::kAbsolute}, {"box_width", FireflyStepScale::kBoxWidth}},
        "scale of the random step of eq. 31"));
    t.push_back(EnumField<O, FireflyEvaluation>(
        "evaluation", [](auto& o) -> auto& { return o.evaluation; },
        {{"per_move", FireflyEvaluation::kPerMove},
         {"per_generation", FireflyEvaluation::kPerGeneration}},
        "when moved fireflies are evaluated"));
    t.push_back(EnumField<O, NoBrighterMove>(
        "no_brighter_move", [](auto& o) -> auto& { return o.no_brighter_move; },
        {{"random_walk", NoBrighterMove::kRandomWalk},
         {"crossover_best", NoBrighterMove::kCrossoverBest},
         {"crossover_mate", NoBrighterMove::kCrossoverMate}},
        "move of a firefly with no brighter one (eq. 33 for CFA)"));
    t.push_back(RealField<O>("crossover_base", [](auto& o) -> auto& { return o.crossover_base; },
                             Rule::OpenClosed(0, 1), "alpha of eq. 32: a = delta alpha^t"));
    t.push_back(EnumField<O, CrossoverSchedule>(
        "crossover_schedule", [](auto& o) -> auto& { return o.crossover_schedule; },
        {{"iteration", CrossoverSchedule::kIteration}, {"annealed", CrossoverSchedule::kAnnealed}},
        "how the bound of the crossover coefficient shrinks (eq. 32)"));
    t.push_back(RealField<O>("crossover_final", [](auto& o) -> auto& { return o.crossover_final; },
                             Rule::OpenClosed(0, 1),
                             "crossover bound at the end of the budget (annealed)"));
    t.push_back(EnumField<O, BoundHandling>(
        "bound_handling", [](auto& o) -> auto& { return o.bound_handling; },
        {{"clip", BoundHandling::kClip},
         {"reflect", BoundHandling::kReflect},
         {"random_reinit", BoundHandling::kRandomReinit}},
        "what to do with a coordinate outside the box"));
    return t;
  }();
  return table;
}

bool FireflyOptions::IsValid(std::string* why) const {
  if (!CheckOptionFields(*this, Table(), "FireflyOptions", why)) return false;
  if (beta_min > beta0) {
    if (why != nullptr) {
      std::ostringstream os;
      os << "FireflyOptions::beta_min = " << beta_min << "; must be <= beta0 = " << beta0;
      *why = os.str();
    }
    return false;
  }
  if (!stop.IsBounded()) {
    if (why != nullptr) {
      *why = "FireflyOptions::max_iterations = 0; with max_evaluations = 0 and time_limit_s = 0 "
             "the run has no end: set one of them > 0";
    }
    return false;
  }
  return true;
}

OptionMap FireflySolver::GetOptions() const {
  return GetOptionFields(options_, FireflyOptions::Table());
}

double FireflySolver::CrossoverCoefficient(double crossover_base, int iteration, double delta) {
  return delta * std::pow(crossover_base, iteration);
}

double FireflySolver::CrossoverBound(const FireflyOptions& options, int iteration,
                                     double progress) {
  if (options.crossover_schedule == CrossoverSchedule::kIteration) {
    return std::pow(options.crossover_base, iteration);  // eq. 32 without delta
  }
  return std::pow(options.crossover_final, progress);
}

namespace {

enum class MoveKind { kAttraction, kUnconditional, kGreedy };

// The state and moves of one run; the solver object itself stays const.
class FireflyRun {
 public:
  FireflyRun(const FireflyOptions& options, SolverContext& context)
      : o_(options), ctx_(context), n_(context.dimension()) {
    width_.resize(n_);
    for (int m = 0; m < n_; ++m) width_[m] = ctx_.bounds().upper[m] - ctx_.bounds().lower[m];
  }

  void Run() {
    const int s = o_.population_size;
    pop_ = ctx_.InitialPopulation(s);
    f_ = ctx_.EvaluateInitial(pop_);
    while (!ctx_.stopped()) {
      const int t = ctx_.iteration() + 1;
      alpha_t_ = AlphaAt(t);
      crossover_scale_ = FireflySolver::CrossoverBound(o_, t, ctx_.Progress());
      if (o_.evaluation == FireflyEvaluation::kPerMove) {
        IterationPerMove();
      } else {
        IterationPerGeneration();
      }
      ctx_.EndIteration(*std::min_element(f_.begin(), f_.end()));
    }
    ctx_.SetFinalPopulation(std::move(pop_), std::move(f_));
  }

 private:
  double AlphaAt(int t) const {
    switch (o_.alpha_schedule) {
      case AlphaSchedule::kConstant: return o_.alpha;
      case AlphaSchedule::kGeometric: return o_.alpha * std::pow(o_.alpha_decay, t);
      case AlphaSchedule::kAnnealed:
        if (o_.alpha <= 0.0) return 0.0;
        return o_.alpha * std::pow(o_.alpha_final / o_.alpha, ctx_.Progress());
    }
    return o_.alpha;
  }

  double Distance2(const std::vector<double>& a, const std::vector<double>& b) const {
    double r2 = 0.0;
    if (o_.distance == FireflyDistance::kEuclidean) {
      for (int m = 0; m < n_; ++m) r2 += (a[m] - b[m]) * (a[m] - b[m]);
      return r2;
    }
    for (int m = 0; m < n_; ++m) {
      if (width_[m] > 0.0) {
        const double d = (a[m] - b[m]) / width_[m];
        r2 += d * d;
      }
    }
    return r2 / n_;
  }

  double StepScale(int m) const {
    return o_.step_scale == FireflyStepScale::kBoxWidth ? width_[m] : 1.0;
  }

  // Eq. 31 in place: x += beta(r) (y - x) + alpha (u - 1/2) scale.
  void Attract(std::vector<double>& x, const std::vector<double>& y) {
    const double r2 = Distance2(x, y);
    const double beta = o_.beta_min + (o_.beta0 - o_.beta_min) * std::exp(-o_.gamma * r2);
    for (int m = 0; m < n_; ++m) {
      x[m] += beta * (y[m] - x[m]) + alpha_t_ * (Uniform01(ctx_.rng()) - 0.5) * StepScale(m);
    }
  }

  // The move of firefly i when no firefly is brighter; returns how to accept it.
  MoveKind NoBrighter(int i, std::vector<double>& x) {
    const std::vector<double>& best = ctx_.best_x();
    switch (o_.no_brighter_move) {
      case NoBrighterMove::kRandomWalk:
        for (int m = 0; m < n_; ++m) {
          x[m] += alpha_t_ * (Uniform01(ctx_.rng()) - 0.5) * StepScale(m);
        }
        ctx_.AddCounter("random_walk_moves", 1);
        return MoveKind::kUnconditional;
      case NoBrighterMove::kCrossoverBest: {
        // Eq. 32-33: x_i = a x_i + (1 - a) x_best.
        const double a = crossover_scale_ * Uniform01(ctx_.rng());
        for (int m = 0; m < n_; ++m) x[m] = a * x[m] + (1.0 - a) * best[m];
        ctx_.AddCounter("crossover_moves", 1);
        return MoveKind::kUnconditional;
      }
      case NoBrighterMove::kCrossoverMate: {
        int k = UniformIndex(ctx_.rng(), o_.population_size - 1);
        if (k >= i) ++k;
        const double a = crossover_scale_ * Uniform01(ctx_.rng());
        const std::vector<double>& mate = pop_[k];
        for (int m = 0; m < n_; ++m) x[m] = best[m] + a * (mate[m] - best[m]);
        ctx_.AddCounter("crossover_moves", 1);
        return MoveKind::kGreedy;
      }
    }
    return MoveKind::kUnconditional;
  }

  // Pseudo-code steps 7-12 read literally: every move is evaluated at once, and later
  // comparisons see the new brightness and position.
  void IterationPerMove() {
    const int s = o_.population_size;
    std::vector<double> x(n_);
    for (int i = 0; i < s; ++i) {
      bool had_brighter = false;
      for (int j = 0; j < s; ++j) {
        if (j == i || !(f_[j] < f_[i])) continue;
        had_brighter = true;
        x = pop_[i];
        Attract(x, pop_[j]);
        ApplyBoundHandling(o_.bound_handling, ctx_.bounds(), x, ctx_.rng());
        double fx = 0.0;
        if (!ctx_.Evaluate(x, &fx)) return;  // budget spent: end the iteration here
        pop_[i] = x;
        f_[i] = fx;
        ctx_.AddCounter("attraction_moves", 1);
      }
      if (had_brighter) continue;
      x = pop_[i];
      const MoveKind kind = NoBrighter(i, x);
      ApplyBoundHandling(o_.bound_handling, ctx_.bounds(), x, ctx_.rng());
      double fx = 0.0;
      if (!ctx_.Evaluate(x, &fx)) return;
      Accept(i, kind, x, fx);
    }
  }

  // All moves against the positions and brightness at the start of the iteration, then one
  // batch evaluation (parallel when enabled). Random draws all happen before the batch.
  void IterationPerGeneration() {
    const int s = o_.population_size;
    std::vector<std::vector<double>> candidates(s);
    std::vector<MoveKind> kinds(s);
    for (int i = 0; i < s; ++i) {
      std::vector<double> x = pop_[i];
      bool had_brighter = false;
      for (int j = 0; j < s; ++j) {
        if (j == i || !(f_[j] < f_[i])) continue;
        had_brighter = true;
        Attract(x, pop_[j]);
      }
      kinds[i] = had_brighter ? MoveKind::kAttraction : NoBrighter(i, x);
      ApplyBoundHandling(o_.bound_handling, ctx_.bounds(), x, ctx_.rng());
      candidates[i] = std::move(x);
    }
    std::vector<double> fc(s);
    const int k = ctx_.EvaluateBatch(candidates, fc);
    for (int i = 0; i < k; ++i) {
      if (kinds[i] == MoveKind::kAttraction) ctx_.AddCounter("attraction_moves", 1);
      Accept(i, kinds[i], candidates[i], fc[i]);
    }
  }

  void Accept(int i, MoveKind kind, const std::vector<double>& x, double fx) {
    if (kind == MoveKind::kGreedy && !(fx < f_[i])) return;
    if (kind == MoveKind::kGreedy) ctx_.AddCounter("crossover_accepted", 1);
    pop_[i] = x;
    f_[i] = fx;
  }

  const FireflyOptions& o_;
  SolverContext& ctx_;
  const int n_;
  std::vector<double> width_;
  std::vector<std::vector<double>> pop_;
  std::vector<double> f_;
  double alpha_t_ = 0.0;
  double crossover_scale_ = 1.0;
};

}  // namespace

void FireflySolver::Run(SolverContext& context) const { FireflyRun(options_, context).Run(); }

}  // namespace kinetune::solvers
