#include "baselines.h"

#include <algorithm>
#include <cmath>
#include <mutex>
#include <vector>

#include "kinetune/solvers/random.h"
#include "kinetune/solvers/registry.h"
#include "kinetune/solvers/solver_context.h"

namespace kinetune::validation {

using solvers::IntegerField;
using solvers::OptionMap;
using solvers::OptionTable;
using solvers::RealField;
using solvers::Rule;
using solvers::Uniform01;
using solvers::UniformIndex;

const OptionTable<DeOptions>& DeOptions::Table() {
  using O = DeOptions;
  static const OptionTable<O> table = [] {
    OptionTable<O> t;
    solvers::AppendSolverOptionFields(&t);
    t.push_back(IntegerField<O>(
        "population_size", [](auto& o) -> auto& { return o.population_size; }, Rule::AtLeast(4),
        "NP"));
    t.push_back(RealField<O>("f", [](auto& o) -> auto& { return o.f; }, Rule::GreaterThan(0),
                             "differential weight F"));
    t.push_back(RealField<O>("cr", [](auto& o) -> auto& { return o.cr; }, Rule::Closed(0, 1),
                             "crossover rate CR"));
    return t;
  }();
  return table;
}

bool DeOptions::IsValid(std::string* why) const {
  if (!solvers::CheckOptionFields(*this, Table(), "DeOptions", why)) return false;
  if (!stop.IsBounded()) {
    if (why != nullptr) *why = "DeOptions::max_evaluations = 0; the run needs a bound";
    return false;
  }
  return true;
}

OptionMap DeSolver::GetOptions() const { return GetOptionFields(options_, DeOptions::Table()); }

void DeSolver::Run(solvers::SolverContext& ctx) const {
  const DeOptions& o = options_;
  const int np = o.population_size;
  const int n = ctx.dimension();
  auto pop = ctx.InitialPopulation(np);
  auto f = ctx.EvaluateInitial(pop);
  std::vector<std::vector<double>> trials(np, std::vector<double>(n));
  std::vector<double> ft(np);
  while (!ctx.stopped()) {
    for (int i = 0; i < np; ++i) {
      int r1, r2, r3;
      do r1 = UniformIndex(ctx.rng(), np); while (r1 == i);
      do r2 = UniformIndex(ctx.rng(), np); while (r2 == i || r2 == r1);
      do r3 = UniformIndex(ctx.rng(), np); while (r3 == i || r3 == r1 || r3 == r2);
      const int jrand = UniformIndex(ctx.rng(), n);
      for (int m = 0; m < n; ++m) {
        const bool take = m == jrand || Uniform01(ctx.rng()) < o.cr;
        const double v = pop[r1][m] + o.f * (pop[r2][m] - pop[r3][m]);
        trials[i][m] = take ? std::clamp(v, ctx.bounds().lower[m], ctx.bounds().upper[m])
                            : pop[i][m];
      }
    }
    const int k = ctx.EvaluateBatch(trials, ft);
    for (int i = 0; i < k; ++i) {
      if (ft[i] <= f[i]) {
        pop[i] = trials[i];
        f[i] = ft[i];
      }
    }
    ctx.EndIteration(*std::min_element(f.begin(), f.end()));
  }
  ctx.SetFinalPopulation(std::move(pop), std::move(f));
}

const OptionTable<PsoOptions>& PsoOptions::Table() {
  using O = PsoOptions;
  static const OptionTable<O> table = [] {
    OptionTable<O> t;
    solvers::AppendSolverOptionFields(&t);
    t.push_back(IntegerField<O>(
        "population_size", [](auto& o) -> auto& { return o.population_size; }, Rule::AtLeast(2),
        "particles"));
    t.push_back(RealField<O>("inertia", [](auto& o) -> auto& { return o.inertia; },
                             Rule::AtLeast(0), "inertia / constriction weight"));
    t.push_back(RealField<O>("c1", [](auto& o) -> auto& { return o.c1; }, Rule::AtLeast(0),
                             "cognitive coefficient"));
    t.push_back(RealField<O>("c2", [](auto& o) -> auto& { return o.c2; }, Rule::AtLeast(0),
                             "social coefficient"));
    t.push_back(RealField<O>("vmax_fraction", [](auto& o) -> auto& { return o.vmax_fraction; },
                             Rule::GreaterThan(0), "velocity clamp, fraction of the box width"));
    return t;
  }();
  return table;
}

bool PsoOptions::IsValid(std::string* why) const {
  if (!solvers::CheckOptionFields(*this, Table(), "PsoOptions", why)) return false;
  if (!stop.IsBounded()) {
    if (why != nullptr) *why = "PsoOptions::max_evaluations = 0; the run needs a bound";
    return false;
  }
  return true;
}

OptionMap PsoSolver::GetOptions() const { return GetOptionFields(options_, PsoOptions::Table()); }

void PsoSolver::Run(solvers::SolverContext& ctx) const {
  const PsoOptions& o = options_;
  const int s = o.population_size;
  const int n = ctx.dimension();
  const auto& lo = ctx.bounds().lower;
  const auto& hi = ctx.bounds().upper;
  auto x = ctx.InitialPopulation(s);
  auto f = ctx.EvaluateInitial(x);
  auto p = x;  // personal bests
  auto fp = f;
  std::vector<std::vector<double>> v(s, std::vector<double>(n));
  for (int i = 0; i < s; ++i) {
    for (int m = 0; m < n; ++m) {
      // SPSO-2007 style start: half the difference to a random point of the box.
      v[i][m] = 0.5 * (solvers::Uniform(ctx.rng(), lo[m], hi[m]) - x[i][m]);
    }
  }
  while (!ctx.stopped()) {
    const int g = static_cast<int>(std::min_element(fp.begin(), fp.end()) - fp.begin());
    const std::vector<double> best = p[g];
    for (int i = 0; i < s; ++i) {
      for (int m = 0; m < n; ++m) {
        const double vmax = o.vmax_fraction * (hi[m] - lo[m]);
        double vm = o.inertia * v[i][m] + o.c1 * Uniform01(ctx.rng()) * (p[i][m] - x[i][m]) +
                    o.c2 * Uniform01(ctx.rng()) * (best[m] - x[i][m]);
        vm = std::clamp(vm, -vmax, vmax);
        double xm = x[i][m] + vm;
        if (xm < lo[m] || xm > hi[m]) {
          xm = std::clamp(xm, lo[m], hi[m]);
          vm = 0.0;
        }
        v[i][m] = vm;
        x[i][m] = xm;
      }
    }
    const int k = ctx.EvaluateBatch(x, f);
    for (int i = 0; i < k; ++i) {
      if (f[i] < fp[i]) {
        p[i] = x[i];
        fp[i] = f[i];
      }
    }
    ctx.EndIteration(*std::min_element(fp.begin(), fp.end()));
  }
  ctx.SetFinalPopulation(std::move(p), std::move(fp));
}

const OptionTable<GaOptions>& GaOptions::Table() {
  using O = GaOptions;
  static const OptionTable<O> table = [] {
    OptionTable<O> t;
    solvers::AppendSolverOptionFields(&t);
    t.push_back(IntegerField<O>(
        "population_size", [](auto& o) -> auto& { return o.population_size; }, Rule::AtLeast(4),
        "individuals (even)"));
    t.push_back(IntegerField<O>("tournament", [](auto& o) -> auto& { return o.tournament; },
                                Rule::AtLeast(1), "tournament size"));
    t.push_back(RealField<O>("crossover_rate", [](auto& o) -> auto& { return o.crossover_rate; },
                             Rule::Closed(0, 1), "probability of SBX for a pair"));
    t.push_back(RealField<O>("sbx_eta", [](auto& o) -> auto& { return o.sbx_eta; },
                             Rule::AtLeast(0), "SBX distribution index"));
    t.push_back(RealField<O>("mutation_eta", [](auto& o) -> auto& { return o.mutation_eta; },
                             Rule::AtLeast(0), "polynomial mutation index"));
    t.push_back(RealField<O>("mutation_rate", [](auto& o) -> auto& { return o.mutation_rate; },
                             Rule::Closed(0, 1), "per-coordinate mutation probability, 0 = 1/n"));
    t.push_back(IntegerField<O>("elites", [](auto& o) -> auto& { return o.elites; },
                                Rule::AtLeast(0), "best individuals kept"));
    return t;
  }();
  return table;
}

bool GaOptions::IsValid(std::string* why) const {
  if (!solvers::CheckOptionFields(*this, Table(), "GaOptions", why)) return false;
  if (population_size % 2 != 0 || elites >= population_size || tournament > population_size) {
    if (why != nullptr) {
      *why = "GaOptions::population_size must be even and larger than elites and tournament";
    }
    return false;
  }
  if (!stop.IsBounded()) {
    if (why != nullptr) *why = "GaOptions::max_evaluations = 0; the run needs a bound";
    return false;
  }
  return true;
}

OptionMap GaSolver::GetOptions() const { return GetOptionFields(options_, GaOptions::Table()); }

void GaSolver::Run(solvers::SolverContext& ctx) const {
  const GaOptions& o = options_;
  const int np = o.population_size;
  const int n = ctx.dimension();
  const auto& lo = ctx.bounds().lower;
  const auto& hi = ctx.bounds().upper;
  const double pm = o.mutation_rate > 0.0 ? o.mutation_rate : 1.0 / n;
  auto pop = ctx.InitialPopulation(np);
  auto f = ctx.EvaluateInitial(pop);
  auto select = [&]() {
    int best = UniformIndex(ctx.rng(), np);
    for (int t = 1; t < o.tournament; ++t) {
      const int c = UniformIndex(ctx.rng(), np);
      if (f[c] < f[best]) best = c;
    }
    return best;
  };
  while (!ctx.stopped()) {
    std::vector<int> order(np);
    for (int i = 0; i < np; ++i) order[i] = i;
    std::stable_sort(order.begin(), order.end(), [&](int a, int b) { return f[a] < f[b]; });
    std::vector<std::vector<double>> children;
    while (static_cast<int>(children.size()) < np - o.elites) {
      std::vector<double> a = pop[select()], b = pop[select()];
      if (Uniform01(ctx.rng()) < o.crossover_rate) {
        for (int m = 0; m < n; ++m) {  // SBX, per coordinate with probability 1/2
          if (Uniform01(ctx.rng()) >= 0.5) continue;
          const double u = Uniform01(ctx.rng());
          const double beta = u <= 0.5 ? std::pow(2.0 * u, 1.0 / (o.sbx_eta + 1.0))
                                       : std::pow(1.0 / (2.0 * (1.0 - u)), 1.0 / (o.sbx_eta + 1.0));
          const double c1 = 0.5 * ((1.0 + beta) * a[m] + (1.0 - beta) * b[m]);
          const double c2 = 0.5 * ((1.0 - beta) * a[m] + (1.0 + beta) * b[m]);
          a[m] = c1;
          b[m] = c2;
        }
      }
      for (std::vector<double>* c : {&a, &b}) {
        for (int m = 0; m < n; ++m) {  // polynomial mutation (basic form)
          if (Uniform01(ctx.rng()) >= pm) continue;
          const double u = Uniform01(ctx.rng());
          const double d = u < 0.5 ? std::pow(2.0 * u, 1.0 / (o.mutation_eta + 1.0)) - 1.0
                                   : 1.0 - std::pow(2.0 * (1.0 - u), 1.0 / (o.mutation_eta + 1.0));
          (*c)[m] += d * (hi[m] - lo[m]);
        }
        for (int m = 0; m < n; ++m) (*c)[m] = std::clamp((*c)[m], lo[m], hi[m]);
      }
      children.push_back(std::move(a));
      if (static_cast<int>(children.size()) < np - o.elites) children.push_back(std::move(b));
    }
    std::vector<double> fc(children.size());
    const int k = ctx.EvaluateBatch(children, fc);
    std::vector<std::vector<double>> next;
    std::vector<double> fnext;
    for (int e = 0; e < o.elites; ++e) {
      next.push_back(pop[order[e]]);
      fnext.push_back(f[order[e]]);
    }
    for (int i = 0; i < k; ++i) {
      next.push_back(std::move(children[i]));
      fnext.push_back(fc[i]);
    }
    for (int i = o.elites + k; i < np; ++i) {  // budget ran out mid-generation: keep the rest
      next.push_back(pop[order[i]]);
      fnext.push_back(f[order[i]]);
    }
    pop = std::move(next);
    f = std::move(fnext);
    ctx.EndIteration(*std::min_element(f.begin(), f.end()));
  }
  ctx.SetFinalPopulation(std::move(pop), std::move(f));
}

namespace {
template <class O, class S>
std::unique_ptr<solvers::Solver> Make(const OptionMap& map, std::string* error,
                                      const char* struct_name) {
  O o;
  OptionMap rest = map;
  rest.erase("preset");  // one configuration: the textbook one
  std::string why;
  if (!solvers::SetOptionFields(&o, O::Table(), struct_name, rest, &why) || !o.IsValid(&why)) {
    if (error != nullptr) *error = why;
    return nullptr;
  }
  return std::make_unique<S>(std::move(o));
}
}  // namespace

void RegisterBaselines() {
  static std::once_flag once;
  std::call_once(once, [] {
    solvers::RegisterSolver("de", [](const OptionMap& m, std::string* e) {
      return Make<DeOptions, DeSolver>(m, e, "DeOptions");
    });
    solvers::RegisterSolver("pso", [](const OptionMap& m, std::string* e) {
      return Make<PsoOptions, PsoSolver>(m, e, "PsoOptions");
    });
    solvers::RegisterSolver("ga", [](const OptionMap& m, std::string* e) {
      return Make<GaOptions, GaSolver>(m, e, "GaOptions");
    });
  });
}

}  // namespace kinetune::validation
