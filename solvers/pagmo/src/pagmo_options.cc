// The validated options of the pagmo adapters: each field's range is pagmo's own (its
// constructors throw outside them), so a bad value is refused by name before pagmo sees it.

#include <string>

#include "kinetune/solvers/pagmo_solvers.h"

namespace kinetune::solvers {

namespace {

// pagmo's evolve refuses smaller populations (its messages "needs at least N individuals").
constexpr int kMinPopulationDe = 5;
constexpr int kMinPopulationSade = 7;
constexpr int kMinPopulationCmaes = 5;
constexpr int kMinPopulationXnes = 5;
constexpr int kMinPopulationOther = 2;

template <class O>
void AppendPagmoFields(OptionTable<O>* t, int min_population) {
  AppendSolverOptionFields(t);
  t->push_back(IntegerField<O>(
      "population_size", [](auto& o) -> auto& { return o.population_size; },
      Rule::AtLeast(min_population), "individuals (default 20)"));
}

// Common checks after the table: a run needs an end.
template <class O>
bool CheckPagmo(const O& o, std::string* why) {
  if (!CheckOptionFields(o, O::Table(), O::kStructName, why)) return false;
  if (!o.stop.IsBounded()) {
    if (why != nullptr) {
      *why = std::string(O::kStructName) +
             "::max_iterations = 0; with max_evaluations = 0 and time_limit_s = 0 the run has "
             "no end: set one of them > 0";
    }
    return false;
  }
  return true;
}

// -1 selects pagmo's automatic value; otherwise the value must lie in [lo, hi].
template <class O, class Access>
OptionField<O> AutoOrRange(std::string name, Access access, double lo, double hi, std::string doc) {
  OptionField<O> f = RealField<O>(std::move(name), access, Rule::Any(), std::move(doc));
  f.check = [access, lo, hi](const O& o, std::string* why) {
    const double v = access(o);
    if (v == -1.0 || (v >= lo && v <= hi)) return true;
    *why = "= " + internal::FormatNumber(v) + "; must be -1 (automatic) or in [" +
           internal::FormatNumber(lo) + ", " + internal::FormatNumber(hi) + "]";
    return false;
  };
  return f;
}

}  // namespace

const OptionTable<PagmoAbcOptions>& PagmoAbcOptions::Table() {
  using O = PagmoAbcOptions;
  static const OptionTable<O> table = [] {
    OptionTable<O> t;
    AppendPagmoFields(&t, kMinPopulationOther);
    t.push_back(IntegerField<O>(
        "limit", [](auto& o) -> auto& { return o.limit; }, Rule::AtLeast(1),
        "failures before a source is abandoned"));
    return t;
  }();
  return table;
}
bool PagmoAbcOptions::IsValid(std::string* why) const { return CheckPagmo(*this, why); }

const OptionTable<PagmoDeOptions>& PagmoDeOptions::Table() {
  using O = PagmoDeOptions;
  static const OptionTable<O> table = [] {
    OptionTable<O> t;
    AppendPagmoFields(&t, kMinPopulationDe);
    t.push_back(RealField<O>(
        "F", [](auto& o) -> auto& { return o.F; }, Rule::Closed(0, 2),
        "weight of the difference vector"));
    t.push_back(RealField<O>(
        "CR", [](auto& o) -> auto& { return o.CR; }, Rule::Closed(0, 1), "crossover probability"));
    t.push_back(IntegerField<O>(
        "variant", [](auto& o) -> auto& { return o.variant; }, Rule::Closed(1, 10),
        "mutation variant, pagmo's numbering (2 = rand/1/exp)"));
    return t;
  }();
  return table;
}
bool PagmoDeOptions::IsValid(std::string* why) const { return CheckPagmo(*this, why); }

const OptionTable<PagmoSadeOptions>& PagmoSadeOptions::Table() {
  using O = PagmoSadeOptions;
  static const OptionTable<O> table = [] {
    OptionTable<O> t;
    AppendPagmoFields(&t, kMinPopulationSade);
    t.push_back(IntegerField<O>(
        "variant", [](auto& o) -> auto& { return o.variant; }, Rule::Closed(1, 18),
        "mutation variant, pagmo's numbering (2 = rand/1/exp)"));
    t.push_back(IntegerField<O>(
        "variant_adptv", [](auto& o) -> auto& { return o.variant_adptv; }, Rule::Closed(1, 2),
        "F and CR adaptation: 1 = jDE, 2 = iDE"));
    return t;
  }();
  return table;
}
bool PagmoSadeOptions::IsValid(std::string* why) const { return CheckPagmo(*this, why); }

const OptionTable<PagmoPsoOptions>& PagmoPsoOptions::Table() {
  using O = PagmoPsoOptions;
  static const OptionTable<O> table = [] {
    OptionTable<O> t;
    AppendPagmoFields(&t, kMinPopulationOther);
    t.push_back(RealField<O>(
        "omega", [](auto& o) -> auto& { return o.omega; }, Rule::Closed(0, 1),
        "inertia weight or constriction factor"));
    t.push_back(RealField<O>(
        "eta1", [](auto& o) -> auto& { return o.eta1; }, Rule::Closed(0, 4), "social component"));
    t.push_back(RealField<O>(
        "eta2", [](auto& o) -> auto& { return o.eta2; }, Rule::Closed(0, 4),
        "cognitive component"));
    t.push_back(RealField<O>(
        "max_vel", [](auto& o) -> auto& { return o.max_vel; }, Rule::OpenClosed(0, 1),
        "largest velocity, fraction of the box"));
    t.push_back(IntegerField<O>(
        "variant", [](auto& o) -> auto& { return o.variant; }, Rule::Closed(1, 6),
        "pagmo's pso variant (5 = constriction)"));
    t.push_back(IntegerField<O>(
        "neighb_type", [](auto& o) -> auto& { return o.neighb_type; }, Rule::Closed(1, 4),
        "topology: 1 gbest, 2 lbest, 3 von Neumann, 4 adaptive random"));
    t.push_back(IntegerField<O>(
        "neighb_param", [](auto& o) -> auto& { return o.neighb_param; }, Rule::AtLeast(1),
        "lbest neighbours / adaptive out-degree"));
    t.push_back(BoolField<O>(
        "generational", [](auto& o) -> auto& { return o.generational; },
        "pso_gen: move the swarm, then evaluate it as one batch"));
    return t;
  }();
  return table;
}
bool PagmoPsoOptions::IsValid(std::string* why) const {
  if (!CheckPagmo(*this, why)) return false;
  if (neighb_type == 2 && neighb_param >= population_size) {
    // pagmo's lbest ring needs fewer neighbours than particles.
    if (why != nullptr) {
      *why = "PagmoPsoOptions::neighb_param = " + std::to_string(neighb_param) +
             "; with neighb_type = 2 (lbest) it must be < population_size = " +
             std::to_string(population_size);
    }
    return false;
  }
  return true;
}

const OptionTable<PagmoCmaesOptions>& PagmoCmaesOptions::Table() {
  using O = PagmoCmaesOptions;
  static const OptionTable<O> table = [] {
    OptionTable<O> t;
    AppendPagmoFields(&t, kMinPopulationCmaes);
    t.push_back(AutoOrRange<O>(
        "cc", [](auto& o) -> auto& { return o.cc; }, 0, 1, "cumulation constant of C"));
    t.push_back(AutoOrRange<O>(
        "cs", [](auto& o) -> auto& { return o.cs; }, 0, 1, "cumulation constant of sigma"));
    t.push_back(AutoOrRange<O>(
        "c1", [](auto& o) -> auto& { return o.c1; }, 0, 1, "learning rate of the rank-one update"));
    t.push_back(AutoOrRange<O>(
        "cmu", [](auto& o) -> auto& { return o.cmu; }, 0, 1,
        "learning rate of the rank-mu update"));
    t.push_back(RealField<O>(
        "sigma0", [](auto& o) -> auto& { return o.sigma0; }, Rule::OpenClosed(0, 1),
        "initial step, fraction of the box"));
    t.push_back(RealField<O>(
        "ftol", [](auto& o) -> auto& { return o.ftol; }, Rule::AtLeast(0),
        "pagmo's exit on the population's spread in f, 0 = off"));
    t.push_back(RealField<O>(
        "xtol", [](auto& o) -> auto& { return o.xtol; }, Rule::AtLeast(0),
        "pagmo's exit on the step length, 0 = off"));
    return t;
  }();
  return table;
}
bool PagmoCmaesOptions::IsValid(std::string* why) const { return CheckPagmo(*this, why); }

const OptionTable<PagmoSgaOptions>& PagmoSgaOptions::Table() {
  using O = PagmoSgaOptions;
  static const OptionTable<O> table = [] {
    OptionTable<O> t;
    AppendPagmoFields(&t, kMinPopulationOther);
    t.push_back(RealField<O>(
        "cr", [](auto& o) -> auto& { return o.cr; }, Rule::Closed(0, 1), "crossover probability"));
    t.push_back(RealField<O>(
        "eta_c", [](auto& o) -> auto& { return o.eta_c; }, Rule::Closed(1, 100),
        "sbx distribution index"));
    t.push_back(RealField<O>(
        "m", [](auto& o) -> auto& { return o.m; }, Rule::Closed(0, 1),
        "mutation probability per gene"));
    t.push_back(RealField<O>(
        "param_m", [](auto& o) -> auto& { return o.param_m; }, Rule::Closed(0, 100),
        "polynomial: distribution index in [1, 100]; else width in [0, 1]"));
    t.push_back(IntegerField<O>(
        "param_s", [](auto& o) -> auto& { return o.param_s; }, Rule::AtLeast(1),
        "tournament size / truncation size"));
    t.push_back(EnumField<O, PagmoSgaCrossover>(
        "crossover", [](auto& o) -> auto& { return o.crossover; },
        {{"exponential", PagmoSgaCrossover::kExponential},
         {"binomial", PagmoSgaCrossover::kBinomial},
         {"single", PagmoSgaCrossover::kSingle},
         {"sbx", PagmoSgaCrossover::kSbx}},
        "crossover"));
    t.push_back(EnumField<O, PagmoSgaMutation>(
        "mutation", [](auto& o) -> auto& { return o.mutation; },
        {{"polynomial", PagmoSgaMutation::kPolynomial},
         {"gaussian", PagmoSgaMutation::kGaussian},
         {"uniform", PagmoSgaMutation::kUniform}},
        "mutation"));
    t.push_back(EnumField<O, PagmoSgaSelection>(
        "selection", [](auto& o) -> auto& { return o.selection; },
        {{"tournament", PagmoSgaSelection::kTournament},
         {"truncated", PagmoSgaSelection::kTruncated}},
        "selection"));
    return t;
  }();
  return table;
}
bool PagmoSgaOptions::IsValid(std::string* why) const {
  if (!CheckPagmo(*this, why)) return false;
  auto fail = [why](const std::string& message) {
    if (why != nullptr) *why = message;
    return false;
  };
  const std::string m_value = internal::FormatNumber(param_m);
  if (mutation == PagmoSgaMutation::kPolynomial && param_m < 1.0) {
    return fail("PagmoSgaOptions::param_m = " + m_value +
                "; with mutation = polynomial it is a distribution index in [1, 100]");
  }
  if (mutation != PagmoSgaMutation::kPolynomial && param_m > 1.0) {
    return fail("PagmoSgaOptions::param_m = " + m_value +
                "; with mutation = gaussian or uniform it is a width in [0, 1]");
  }
  if (param_s > population_size) {
    return fail("PagmoSgaOptions::param_s = " + std::to_string(param_s) +
                "; must be <= population_size = " + std::to_string(population_size));
  }
  if (crossover == PagmoSgaCrossover::kSbx && population_size % 2 != 0) {
    return fail("PagmoSgaOptions::population_size = " + std::to_string(population_size) +
                "; crossover = sbx needs an even population");
  }
  return true;
}

const OptionTable<PagmoXnesOptions>& PagmoXnesOptions::Table() {
  using O = PagmoXnesOptions;
  static const OptionTable<O> table = [] {
    OptionTable<O> t;
    AppendPagmoFields(&t, kMinPopulationXnes);
    t.push_back(AutoOrRange<O>(
        "eta_mu", [](auto& o) -> auto& { return o.eta_mu; }, 0, 1, "learning rate of the mean"));
    t.push_back(AutoOrRange<O>(
        "eta_sigma", [](auto& o) -> auto& { return o.eta_sigma; }, 0, 1,
        "learning rate of the step"));
    t.push_back(AutoOrRange<O>(
        "eta_b", [](auto& o) -> auto& { return o.eta_b; }, 0, 1, "learning rate of the shape"));
    t.push_back(AutoOrRange<O>(
        "sigma0", [](auto& o) -> auto& { return o.sigma0; }, 0, 1,
        "initial step, fraction of the box"));
    t.push_back(RealField<O>(
        "ftol", [](auto& o) -> auto& { return o.ftol; }, Rule::AtLeast(0),
        "pagmo's exit on the population's spread in f, 0 = off"));
    t.push_back(RealField<O>(
        "xtol", [](auto& o) -> auto& { return o.xtol; }, Rule::AtLeast(0),
        "pagmo's exit on the step length, 0 = off"));
    return t;
  }();
  return table;
}
bool PagmoXnesOptions::IsValid(std::string* why) const { return CheckPagmo(*this, why); }

}  // namespace kinetune::solvers
