#include "kinetune/solvers/abc.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>
#include <optional>
#include <sstream>

namespace kinetune::solvers {

AbcOptions AbcOptions::Paper() { return AbcOptions{}; }

AbcOptions AbcOptions::Kinetune() {
  AbcOptions o;
  o.selection = AbcSelection::kObjective;
  o.accept_equal = false;
  o.limit_factor = 0.25;
  o.scout_rule = ScoutRule::kAroundBest;
  o.phase_update = PhaseUpdate::kSynchronous;
  // Measured on the tracking problem (validation/TUNING.md): the colony's spread is the wrong
  // scale for eq. 36's step at n = 189 (a collapsed hand-over gives steps of 0.004 of the box,
  // a uniform one steps of the whole box); a step per source and coordinate that adapts to
  // successes, onlookers that all refine the best source, and about two coordinates per candidate
  // took the circle to its floor (J = 0.001833) and the lemniscate from 0.0030 to 0.0023.
  o.step_rule = AbcStepRule::kAdaptive;
  o.onlooker_rule = OnlookerRule::kBest;
  o.modification_rate = 0.01;
  // With every onlooker on the best source its failure counter runs fastest; abandoning it
  // restarts the refinement from a worse point (Sphere-10 inside CFA-ABC: 1.6 instead of
  // 1e-18 at 20,000 evaluations). The tracking problem never reached the limit there.
  o.keep_best_source = true;
  return o;
}

int AbcOptions::EffectiveLimit(int dimension) const {
  if (limit > 0) return limit;
  const double colony = food_sources + EffectiveOnlookers();
  return std::max(1, static_cast<int>(std::lround(limit_factor * colony * dimension)));
}

const OptionTable<AbcOptions>& AbcOptions::Table() {
  using O = AbcOptions;
  static const OptionTable<O> table = [] {
    OptionTable<O> t;
    AppendSolverOptionFields(&t);
    t.push_back(IntegerField<O>("food_sources", [](auto& o) -> auto& { return o.food_sources; },
                                Rule::AtLeast(2), "food sources = employed bees (Table 3: 20)"));
    t.push_back(IntegerField<O>("onlookers", [](auto& o) -> auto& { return o.onlookers; },
                                Rule::AtLeast(0), "onlooker bees, 0 = food_sources"));
    t.push_back(IntegerField<O>("limit", [](auto& o) -> auto& { return o.limit; }, Rule::AtLeast(0),
                                "abandonment limit, 0 = limit_factor * colony * dimension"));
    t.push_back(RealField<O>("limit_factor", [](auto& o) -> auto& { return o.limit_factor; },
                             Rule::GreaterThan(0), "automatic limit factor (paper 0.5)"));
    t.push_back(IntegerField<O>(
        "max_scouts_per_cycle", [](auto& o) -> auto& { return o.max_scouts_per_cycle; },
        Rule::AtLeast(0), "scouts per cycle, 0 = every exhausted source (Karaboga: 1)"));
    t.push_back(BoolField<O>("accept_equal", [](auto& o) -> auto& { return o.accept_equal; },
                             "greedy selection accepts ties and resets the counter"));
    t.push_back(EnumField<O, AbcSelection>(
        "selection", [](auto& o) -> auto& { return o.selection; },
        {{"fitness", AbcSelection::kFitness}, {"objective", AbcSelection::kObjective}},
        "what greedy selection compares"));
    t.push_back(EnumField<O, OnlookerRule>(
        "onlooker_rule", [](auto& o) -> auto& { return o.onlooker_rule; },
        {{"roulette", OnlookerRule::kRoulette},
         {"sweep", OnlookerRule::kSweep},
         {"best", OnlookerRule::kBest}},
        "how onlookers choose sources"));
    t.push_back(EnumField<O, ScoutRule>(
        "scout_rule", [](auto& o) -> auto& { return o.scout_rule; },
        {{"random", ScoutRule::kRandom}, {"around_best", ScoutRule::kAroundBest}},
        "where a scout goes"));
    t.push_back(RealField<O>("scout_radius", [](auto& o) -> auto& { return o.scout_radius; },
                             Rule::GreaterThan(0), "around_best radius, fraction of the box"));
    t.push_back(BoolField<O>("keep_best_source",
                             [](auto& o) -> auto& { return o.keep_best_source; },
                             "never abandon the source with the lowest objective"));
    t.push_back(EnumField<O, PhaseUpdate>(
        "phase_update", [](auto& o) -> auto& { return o.phase_update; },
        {{"sequential", PhaseUpdate::kSequential}, {"synchronous", PhaseUpdate::kSynchronous}},
        "whether bees of a phase see earlier updates of the same phase"));
    t.push_back(RealField<O>("phi_max", [](auto& o) -> auto& { return o.phi_max; },
                             Rule::GreaterThan(0), "phi ~ U[-phi_max, phi_max] (eq. 36)"));
    t.push_back(RealField<O>("modification_rate",
                             [](auto& o) -> auto& { return o.modification_rate; },
                             Rule::Closed(0, 1),
                             "probability to change each coordinate, 0 = one coordinate (eq. 36)"));
    t.push_back(RealField<O>("gbest_weight", [](auto& o) -> auto& { return o.gbest_weight; },
                             Rule::AtLeast(0), "GABC: psi ~ U[0, gbest_weight] towards the best"));
    t.push_back(EnumField<O, AbcStepRule>(
        "step_rule", [](auto& o) -> auto& { return o.step_rule; },
        {{"partner", AbcStepRule::kPartner}, {"adaptive", AbcStepRule::kAdaptive}},
        "step of a changed coordinate: phi (x_ij - x_kj) (eq. 36) or phi sigma_ij width_j"));
    t.push_back(RealField<O>("step_initial", [](auto& o) -> auto& { return o.step_initial; },
                             Rule::OpenClosed(0, 1), "adaptive: initial sigma (fraction of box)"));
    t.push_back(RealField<O>("step_expand", [](auto& o) -> auto& { return o.step_expand; },
                             Rule::AtLeast(1), "adaptive: sigma factor after a success"));
    t.push_back(RealField<O>("step_shrink", [](auto& o) -> auto& { return o.step_shrink; },
                             Rule::OpenClosed(0, 1), "adaptive: sigma factor after a failure"));
    t.push_back(RealField<O>("step_min", [](auto& o) -> auto& { return o.step_min; },
                             Rule::GreaterThan(0), "adaptive: smallest sigma"));
    t.push_back(RealField<O>("step_max", [](auto& o) -> auto& { return o.step_max; },
                             Rule::GreaterThan(0), "adaptive: largest sigma"));
    t.push_back(BoolField<O>("shared_phi", [](auto& o) -> auto& { return o.shared_phi; },
                             "one phi per candidate instead of one per coordinate"));
    t.push_back(EnumField<O, OnlookerWeights>(
        "onlooker_weights", [](auto& o) -> auto& { return o.onlooker_weights; },
        {{"fitness", OnlookerWeights::kFitness}, {"rank", OnlookerWeights::kRank}},
        "weights of the onlookers' choice (eq. 37 uses the fitness)"));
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

bool AbcOptions::IsValid(std::string* why) const {
  if (!CheckOptionFields(*this, Table(), "AbcOptions", why)) return false;
  if (!stop.IsBounded()) {
    if (why != nullptr) {
      *why = "AbcOptions::max_iterations = 0; with max_evaluations = 0 and time_limit_s = 0 "
             "the run has no end: set one of them > 0";
    }
    return false;
  }
  return true;
}

OptionMap AbcSolver::GetOptions() const { return GetOptionFields(options_, AbcOptions::Table()); }

namespace internal {

double AbcFitness(double f) {
  if (f >= 0.0) return 1.0 / (1.0 + f);  // +inf -> 0
  return 1.0 + std::fabs(f);
}

int RouletteSelect(std::span<const double> weights, double u) {
  const int n = static_cast<int>(weights.size());
  double sum = 0.0;
  for (double w : weights) sum += w;
  if (!(sum > 0.0) || !std::isfinite(sum)) {
    // No usable weights (all sources infinitely bad, or an infinite fitness): uniform.
    return std::min(n - 1, static_cast<int>(u * n));
  }
  const double target = u * sum;
  double cumulative = 0.0;
  int last_positive = 0;
  for (int i = 0; i < n; ++i) {
    cumulative += weights[i];
    if (weights[i] > 0.0) last_positive = i;
    if (target < cumulative) return i;
  }
  // Rounding can leave target just above the running sum; the last source is a valid pick
  // (forks that loop to n - 1 here never send onlookers to it).
  return last_positive;
}

std::vector<double> RankWeights(std::span<const double> f) {
  const int n = static_cast<int>(f.size());
  std::vector<int> order(n);
  std::iota(order.begin(), order.end(), 0);
  // NaN never reaches here (the framework maps it to +inf); +inf sorts last.
  std::stable_sort(order.begin(), order.end(), [&](int a, int b) { return f[a] < f[b]; });
  std::vector<double> w(n);
  for (int r = 0; r < n; ++r) w[order[r]] = static_cast<double>(n - r);
  return w;
}

std::vector<int> SelectOnlookerSources(OnlookerRule rule, std::span<const double> fitness,
                                       int count, Rng& rng) {
  std::vector<int> sources;
  sources.reserve(count);
  const int n = static_cast<int>(fitness.size());
  if (rule == OnlookerRule::kBest) {
    // The highest weight, the first of equals.
    const int best = static_cast<int>(std::max_element(fitness.begin(), fitness.end()) -
                                      fitness.begin());
    sources.assign(count, best);
    return sources;
  }
  if (rule == OnlookerRule::kRoulette) {
    for (int b = 0; b < count; ++b) sources.push_back(RouletteSelect(fitness, Uniform01(rng)));
    return sources;
  }
  // Karaboga's sweep: p_i = 0.9 fit_i / max fit + 0.1 >= 0.1, so the loop always ends.
  double max_fit = 0.0;
  for (double v : fitness) max_fit = std::max(max_fit, v);
  std::vector<double> p(n, 1.0);
  if (max_fit > 0.0 && std::isfinite(max_fit)) {
    for (int i = 0; i < n; ++i) p[i] = 0.9 * fitness[i] / max_fit + 0.1;
  }
  for (int i = 0; static_cast<int>(sources.size()) < count; i = (i + 1) % n) {
    if (Uniform01(rng) < p[i]) sources.push_back(i);
  }
  return sources;
}

}  // namespace internal

namespace {

class AbcRun {
 public:
  AbcRun(const AbcOptions& options, SolverContext& context)
      : o_(options), ctx_(context), n_(context.dimension()), sn_(options.food_sources) {}

  void Run() {
    limit_ = o_.EffectiveLimit(n_);
    ctx_.summary().counters["limit"] = limit_;
    pop_ = ctx_.InitialPopulation(sn_);
    f_ = ctx_.EvaluateInitial(pop_);
    trial_.assign(sn_, 0);
    onlooker_visits_.assign(sn_, 0);
    width_.resize(n_);
    for (int m = 0; m < n_; ++m) width_[m] = ctx_.bounds().upper[m] - ctx_.bounds().lower[m];
    if (o_.step_rule == AbcStepRule::kAdaptive) {
      sigma_.assign(sn_, std::vector<double>(n_, o_.step_initial));
    }
    employed_ = AllSources();
    while (!ctx_.stopped()) RunAhead();
    // How many distinct sources onlookers reached: a fork whose loop stops at SN - 1 shows here.
    std::int64_t visited = 0;
    for (std::int64_t v : onlooker_visits_) visited += v > 0 ? 1 : 0;
    ctx_.AddCounter("onlooker_sources_visited", visited);
    ctx_.SetFinalPopulation(std::move(pop_), std::move(f_));
  }

 private:
  std::vector<int> AllSources() const {
    std::vector<int> all(sn_);
    std::iota(all.begin(), all.end(), 0);
    return all;
  }

  // Eq. 36: v = x_i except v_j = x_ij + phi (x_ij - x_kj), k != i; with the gbest term
  // + psi (best_j - x_ij) (GABC) and, for a modification rate MR > 0, every coordinate changed
  // with probability MR (at least one). With step_rule = adaptive the step of coordinate j is
  // phi sigma_ij (upper_j - lower_j) instead of phi (x_ij - x_kj). The changed coordinates are
  // listed in `changed` for the step adaptation.
  std::vector<double> Neighbour(int i, std::vector<int>& changed) {
    changed.clear();
    std::vector<double> v = pop_[i];
    const int j = UniformIndex(ctx_.rng(), n_);
    int k = UniformIndex(ctx_.rng(), sn_ - 1);
    if (k >= i) ++k;
    if (o_.modification_rate <= 0.0) {
      ChangeCoordinate(i, k, j, v);  // the paper's draw order: j, k, phi
      changed.push_back(j);
    } else {
      if (o_.shared_phi) DrawCoefficients();
      for (int m = 0; m < n_; ++m) {
        if (Uniform01(ctx_.rng()) < o_.modification_rate) {
          ChangeCoordinate(i, k, m, v);
          changed.push_back(m);
        }
      }
      if (changed.empty()) {
        ChangeCoordinate(i, k, j, v);
        changed.push_back(j);
      }
    }
    ApplyBoundHandling(o_.bound_handling, ctx_.bounds(), v, ctx_.rng());
    return v;
  }

  void DrawCoefficients() {
    phi_ = Uniform(ctx_.rng(), -o_.phi_max, o_.phi_max);
    if (o_.gbest_weight > 0.0) psi_ = Uniform(ctx_.rng(), 0.0, o_.gbest_weight);
  }

  void ChangeCoordinate(int i, int k, int j, std::vector<double>& v) {
    if (!o_.shared_phi || o_.modification_rate <= 0.0) DrawCoefficients();
    if (o_.step_rule == AbcStepRule::kPartner) {
      v[j] = pop_[i][j] + phi_ * (pop_[i][j] - pop_[k][j]);
    } else {
      v[j] = pop_[i][j] + phi_ * sigma_[i][j] * width_[j];
    }
    if (o_.gbest_weight > 0.0 && !ctx_.best_x().empty()) {
      v[j] += psi_ * (ctx_.best_x()[j] - pop_[i][j]);
    }
  }

  // Adaptive steps: success widens, failure narrows the changed coordinates' steps.
  void AdaptSteps(int i, const std::vector<int>& changed, bool success) {
    if (o_.step_rule != AbcStepRule::kAdaptive) return;
    const double factor = success ? o_.step_expand : o_.step_shrink;
    for (int m : changed) {
      sigma_[i][m] = std::clamp(sigma_[i][m] * factor, o_.step_min, o_.step_max);
    }
  }

  void ResetSteps(int i) {
    if (o_.step_rule == AbcStepRule::kAdaptive) sigma_[i].assign(n_, o_.step_initial);
  }

  bool Improves(double candidate, double current) const {
    if (o_.selection == AbcSelection::kFitness) {
      const double a = internal::AbcFitness(candidate);
      const double b = internal::AbcFitness(current);
      return o_.accept_equal ? a >= b : a > b;
    }
    return o_.accept_equal ? candidate <= current : candidate < current;
  }

  bool Greedy(int i, std::vector<double>&& v, double fv, const std::vector<int>& changed) {
    const bool success = Improves(fv, f_[i]);
    if (success) {
      pop_[i] = std::move(v);
      f_[i] = fv;
      trial_[i] = 0;
    } else {
      ++trial_[i];
    }
    AdaptSteps(i, changed, success);
    return success;
  }

  // Where the cycle stands: the next bees to draw are onlookers (else employed bees) from
  // entry `next` of their phase's list of sources.
  struct Cursor {
    bool onlookers = false;
    std::size_t next = 0;
    std::vector<int> chosen;  // the onlookers' sources in this cycle
  };

  // Bees whose candidates the algorithm evaluates together: a whole phase when phases are
  // synchronous, one bee when they are sequential. Candidates [first, first + count) of the
  // draw-ahead lists.
  struct Group {
    std::size_t first = 0, count = 0;
    bool opens_onlookers = false;  // the onlookers were chosen just before this group's draws
    bool ends_cycle = false;       // the onlooker phase's last group: scouts, end of iteration
    Cursor after;                  // the cycle's state after the group's draws
    std::optional<Rng> rng_after;  // the engine's state after them (copied, never seeded)
  };

  std::size_t NextGroupSize() const {
    const std::size_t phase = cursor_.onlookers ? static_cast<std::size_t>(o_.EffectiveOnlookers())
                                                : employed_.size();
    return o_.phase_update == PhaseUpdate::kSequential ? 1 : phase - cursor_.next;
  }

  // Draws the next group's candidates, in the algorithm's order of draws.
  Group DrawGroup() {
    Group g;
    g.first = ahead_sources_.size();
    if (cursor_.onlookers && cursor_.next == 0) {
      std::vector<double> fitness(sn_);
      if (o_.onlooker_weights == OnlookerWeights::kRank) {
        fitness = internal::RankWeights(f_);
      } else {
        for (int i = 0; i < sn_; ++i) fitness[i] = internal::AbcFitness(f_[i]);
      }
      cursor_.chosen = internal::SelectOnlookerSources(o_.onlooker_rule, fitness,
                                                       o_.EffectiveOnlookers(), ctx_.rng());
      g.opens_onlookers = true;
    }
    const std::vector<int>& phase = cursor_.onlookers ? cursor_.chosen : employed_;
    g.count = NextGroupSize();
    for (std::size_t b = 0; b < g.count; ++b) {
      const int i = phase[cursor_.next + b];
      ahead_sources_.push_back(i);
      ahead_changed_.emplace_back();
      ahead_.push_back(Neighbour(i, ahead_changed_.back()));
    }
    cursor_.next += g.count;
    if (cursor_.next == phase.size()) {
      g.ends_cycle = cursor_.onlookers;
      cursor_.onlookers = !cursor_.onlookers;
      cursor_.next = 0;
    }
    g.after = cursor_;
    g.rng_after.emplace(ctx_.rng());
    return g;
  }

  // Sources whose counter reached the limit (the best one kept, if so configured), in index
  // order: those the scouts abandon.
  std::vector<int> Exhausted() const {
    std::vector<int> exhausted;
    const int best = static_cast<int>(std::min_element(f_.begin(), f_.end()) - f_.begin());
    for (int i = 0; i < sn_; ++i) {
      if (o_.keep_best_source && i == best) continue;
      if (trial_[i] >= limit_) exhausted.push_back(i);
    }
    return exhausted;
  }

  // True when the scouts would replace a source now.
  bool ScoutsDue() const { return !Exhausted().empty(); }

  // Speculation: the next groups are drawn as if each of their candidates failed, the only
  // outcome that leaves the sources, values and best point as they are (only the failure
  // counters and the steps change, as Greedy would change them), and are evaluated in one
  // batch that fills the problem's SIMD lanes. Replayed in order, each group is committed
  // and selected as the unspeculated algorithm would; the first that changes a source or the
  // best point (or sends a scout, or ends the run) ends the replay, the engine and the cycle
  // set back to just after it, and the groups drawn on the state it changed are dropped,
  // uncounted. So every decision, and the run, is the same with or without speculation: a
  // problem that does not batch gets one group at a time. About 30% of the kinetune preset's
  // bee phases improve a source, so most speculated phases are used.
  void RunAhead() {
    ahead_.clear();
    ahead_sources_.clear();
    ahead_changed_.clear();
    groups_.clear();
    saved_trial_ = trial_;
    saved_sigma_ = sigma_;
    const std::size_t lanes = static_cast<std::size_t>(ctx_.PreferredBatchSize());
    const std::size_t budget = static_cast<std::size_t>(
        std::min<std::int64_t>(ctx_.RemainingEvaluations(), std::numeric_limits<int>::max()));
    do {
      groups_.push_back(DrawGroup());
      const Group& g = groups_.back();
      for (std::size_t c = g.first; c < g.first + g.count; ++c) {
        ++trial_[ahead_sources_[c]];
        AdaptSteps(ahead_sources_[c], ahead_changed_[c], false);
      }
      if (g.ends_cycle && ScoutsDue()) break;
    } while (ahead_.size() + NextGroupSize() <= lanes && ahead_.size() < budget);
    trial_ = saved_trial_;
    sigma_ = saved_sigma_;
    // Only what the budget can still count: the last group may be committed in part.
    values_.resize(ahead_.size());
    const std::size_t evaluated = std::min(ahead_.size(), budget);
    ctx_.EvaluateAhead(std::span<const std::vector<double>>(ahead_.data(), evaluated),
                       std::span<double>(values_.data(), evaluated));

    for (const Group& g : groups_) {
      if (g.opens_onlookers) {
        for (int i : g.after.chosen) ++onlooker_visits_[i];
        ctx_.AddCounter("onlooker_visits", o_.EffectiveOnlookers());
      }
      const double best_before = ctx_.best_f();
      const std::span<const std::vector<double>> points(ahead_.data() + g.first, g.count);
      const int k = ctx_.Commit(points, std::span<const double>(values_.data() + g.first, g.count));
      bool changed = ctx_.best_f() != best_before;
      for (std::size_t c = g.first; c < g.first + k; ++c) {
        changed = Greedy(ahead_sources_[c], std::move(ahead_[c]), values_[c], ahead_changed_[c]) ||
                  changed;
      }
      cursor_ = g.after;
      // The engine as the group's draws left it, before anything else draws (once: the
      // scouts draw after it); after the last group drawn it is there already.
      bool rewound = &g == &groups_.back();
      const auto rewind = [&] {
        if (!rewound) ctx_.rng() = *g.rng_after;
        rewound = true;
      };
      if (static_cast<std::size_t>(k) < g.count) {
        // The budget ran out inside the group: the cycle ends here, without scouts.
        cursor_ = Cursor{};
        rewind();
        ctx_.EndIteration(*std::min_element(f_.begin(), f_.end()));
        return;
      }
      if (g.ends_cycle) {
        if (ScoutsDue()) {
          rewind();
          Scouts();
          changed = true;
        }
        ctx_.EndIteration(*std::min_element(f_.begin(), f_.end()));
        if (ctx_.stopped()) return rewind();
      }
      if (changed) return rewind();
    }
  }

  void Scouts() {
    // The exhausted sources, most exhausted first (ties by index).
    std::vector<int> exhausted = Exhausted();
    std::stable_sort(exhausted.begin(), exhausted.end(),
                     [&](int a, int b) { return trial_[a] > trial_[b]; });
    if (o_.max_scouts_per_cycle > 0 &&
        static_cast<int>(exhausted.size()) > o_.max_scouts_per_cycle) {
      exhausted.resize(o_.max_scouts_per_cycle);
    }
    for (int i : exhausted) {
      std::vector<double> x;
      if (o_.scout_rule == ScoutRule::kRandom) {
        x = ctx_.SamplePoint();  // eq. 34
      } else {
        x = ctx_.best_x();
        for (int m = 0; m < n_; ++m) {
          const double w = ctx_.bounds().upper[m] - ctx_.bounds().lower[m];
          x[m] += Uniform(ctx_.rng(), -1.0, 1.0) * o_.scout_radius * w;
        }
        ApplyBoundHandling(o_.bound_handling, ctx_.bounds(), x, ctx_.rng());
      }
      double fx = 0.0;
      if (!ctx_.Evaluate(x, &fx)) return;
      // The scout replaces the source whatever its value: abandonment, not selection.
      pop_[i] = std::move(x);
      f_[i] = fx;
      trial_[i] = 0;
      ResetSteps(i);
      ctx_.AddCounter("scouts", 1);
    }
  }

  const AbcOptions& o_;
  SolverContext& ctx_;
  const int n_;
  const int sn_;
  std::vector<std::vector<double>> pop_;
  std::vector<double> f_;
  std::vector<int> trial_;
  std::vector<std::int64_t> onlooker_visits_;
  std::vector<double> width_;
  std::vector<std::vector<double>> sigma_;  // adaptive steps, fraction of the box width
  int limit_ = 0;
  std::vector<int> employed_;  // the employed bees' sources: all, in order
  Cursor cursor_;
  // The groups drawn ahead, their candidates, sources, changed coordinates and values.
  std::vector<Group> groups_;
  std::vector<std::vector<double>> ahead_;
  std::vector<int> ahead_sources_;
  std::vector<std::vector<int>> ahead_changed_;
  std::vector<double> values_;
  std::vector<int> saved_trial_;                  // the counters and steps before the draws
  std::vector<std::vector<double>> saved_sigma_;
  double phi_ = 0.0;
  double psi_ = 0.0;
};

}  // namespace

void AbcSolver::Run(SolverContext& context) const { AbcRun(options_, context).Run(); }

}  // namespace kinetune::solvers
