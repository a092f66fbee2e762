#include "kinetune/solvers/solver_context.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>
#include <sstream>
#include <stdexcept>
#include <thread>

namespace kinetune::solvers {

namespace {
constexpr double kInf = std::numeric_limits<double>::infinity();

// The objective contract: a point where the objective is undefined is infinitely bad.
double Sanitize(double f) { return std::isnan(f) ? kInf : f; }

int ResolveThreads(const SolverOptions& options) {
  if (!options.parallel) return 1;
  int n = options.threads;
  if (n <= 0) n = static_cast<int>(std::thread::hardware_concurrency());
  return std::max(1, n);
}
}  // namespace

SolverContext::SolverContext(const Problem& problem, Bounds bounds, const Start& start,
                             const SolverOptions& options, std::string solver_name,
                             std::span<Observer* const> observers)
    : problem_(problem),
      bounds_(std::move(bounds)),
      start_(start),
      options_(options),
      solver_name_(std::move(solver_name)),
      observers_(observers),
      rng_(options.seed),
      num_threads_(ResolveThreads(options)),
      start_time_(std::chrono::steady_clock::now()),
      best_f_(kInf) {
  summary_.solver = solver_name_;
  summary_.problem = problem.Name();
  summary_.dimension = bounds_.Dimension();
  summary_.seed = options.seed;
  summary_.threads = num_threads_;
  summary_.max_evaluations = options.stop.max_evaluations;
}

SolverContext::~SolverContext() = default;

bool SolverContext::AllowsEvaluation() const {
  const std::int64_t max = options_.stop.max_evaluations;
  if (max <= 0 || options_.stop.finish_iteration) return true;
  return evaluations_ < max;
}

std::int64_t SolverContext::RemainingEvaluations() const {
  const std::int64_t max = options_.stop.max_evaluations;
  if (max <= 0 || options_.stop.finish_iteration) {
    return std::numeric_limits<std::int64_t>::max();
  }
  return std::max<std::int64_t>(0, max - evaluations_);
}

void SolverContext::OfferBest(std::span<const double> x, double f) {
  // Strictly better only, so that the first of equal points wins in serial and parallel runs.
  if (f < best_f_ || best_x_.empty()) {
    best_f_ = f;
    best_x_.assign(x.begin(), x.end());
  }
}

bool SolverContext::Evaluate(std::span<const double> x, double* f) {
  if (static_cast<int>(x.size()) != dimension()) {
    throw std::logic_error("solver '" + solver_name_ + "' evaluated a point of size " +
                           std::to_string(x.size()) + " on a problem of dimension " +
                           std::to_string(dimension()));
  }
  if (!AllowsEvaluation()) return false;
  const double value = Sanitize(problem_.Evaluate(x));
  ++evaluations_;
  OfferBest(x, value);
  *f = value;
  return true;
}

int SolverContext::EvaluateBatch(std::span<const std::vector<double>> xs, std::span<double> fs) {
  if (fs.size() < xs.size()) throw std::logic_error("EvaluateBatch: fs shorter than xs");
  const std::size_t k = static_cast<std::size_t>(
      std::min<std::int64_t>(static_cast<std::int64_t>(xs.size()), RemainingEvaluations()));
  if (k == 0) return 0;
  EvaluateAhead(xs.first(k), fs.first(k));
  return Commit(xs.first(k), fs.first(k));
}

void SolverContext::EvaluateAhead(std::span<const std::vector<double>> xs, std::span<double> fs) {
  if (fs.size() < xs.size()) throw std::logic_error("EvaluateAhead: fs shorter than xs");
  for (const std::vector<double>& x : xs) {
    if (static_cast<int>(x.size()) != dimension()) {
      throw std::logic_error("solver '" + solver_name_ + "' evaluated a point of size " +
                             std::to_string(x.size()) + " on a problem of dimension " +
                             std::to_string(dimension()));
    }
  }
  const int k = static_cast<int>(xs.size());
  if (k == 0) return;
  if (k == 1) {
    fs[0] = Sanitize(problem_.Evaluate(xs[0]));
    return;
  }
  // Blocks of the problem's preferred batch size (its SIMD width), spread over the threads;
  // a problem that does not batch gets a block per thread. A batch that fills no more than
  // one block stays on this thread: split, its lanes would run narrower at the same cost and
  // pay the threads' hand-over besides. A batch's values do not depend on how it is split,
  // so neither do the results.
  batch_points_.resize(static_cast<std::size_t>(k));
  for (int i = 0; i < k; ++i) batch_points_[i] = xs[i].data();
  const int width = PreferredBatchSize();
  const int block = width > 1 ? width : (k + num_threads_ - 1) / num_threads_;
  const int blocks = (k + block - 1) / block;
  const auto run_block = [&](int b) {
    const int begin = b * block;
    const int count = std::min(block, k - begin);
    problem_.EvaluateBatch(
        std::span<const double* const>(batch_points_.data() + begin,
                                       static_cast<std::size_t>(count)),
        fs.subspan(static_cast<std::size_t>(begin), static_cast<std::size_t>(count)));
  };
  if (num_threads_ > 1 && blocks > 1) {
    if (!pool_) pool_ = std::make_unique<ThreadPool>(num_threads_);
    // Each task reads its own points and writes its own slots: no shared state, no RNG.
    pool_->ParallelFor(blocks, run_block);
  } else {
    for (int b = 0; b < blocks; ++b) run_block(b);
  }
  for (int i = 0; i < k; ++i) fs[i] = Sanitize(fs[i]);
}

int SolverContext::Commit(std::span<const std::vector<double>> xs, std::span<const double> fs) {
  if (fs.size() < xs.size()) throw std::logic_error("Commit: fs shorter than xs");
  const int k = static_cast<int>(
      std::min<std::int64_t>(static_cast<std::int64_t>(xs.size()), RemainingEvaluations()));
  // Counting and the best-so-far update happen in index order, as in a serial loop.
  for (int i = 0; i < k; ++i) {
    ++evaluations_;
    OfferBest(xs[i], fs[i]);
  }
  return std::max(0, k);
}

std::vector<double> SolverContext::SamplePoint() {
  std::vector<double> x(dimension());
  for (int m = 0; m < dimension(); ++m) x[m] = Uniform(rng_, bounds_.lower[m], bounds_.upper[m]);
  return x;
}

std::vector<std::vector<double>> SolverContext::InitialPopulation(int size) {
  std::vector<std::vector<double>> population;
  population.reserve(size);
  for (const std::vector<double>& p : start_.points) {
    if (static_cast<int>(population.size()) >= size) break;
    population.push_back(p);
  }
  while (static_cast<int>(population.size()) < size) population.push_back(SamplePoint());
  return population;
}

std::vector<double> SolverContext::EvaluateInitial(
    const std::vector<std::vector<double>>& population) {
  const int n = static_cast<int>(population.size());
  std::vector<double> f(n, kInf);
  // Known start values are trusted (a composite's hand-over); the rest are evaluated.
  const int known =
      std::min<int>(n, start_.values.empty() ? 0 : static_cast<int>(start_.values.size()));
  for (int i = 0; i < known; ++i) {
    f[i] = Sanitize(start_.values[i]);
    OfferBest(population[i], f[i]);
  }
  std::span<const std::vector<double>> rest(population.data() + known, n - known);
  const int evaluated = EvaluateBatch(rest, std::span<double>(f.data() + known, n - known));
  summary_.initial_f = *std::min_element(f.begin(), f.end());
  RecordHistory();
  if (known + evaluated > 0 &&
      std::none_of(f.begin(), f.begin() + known + evaluated,
                   [](double v) { return std::isfinite(v); })) {
    Stop(TerminationReason::kNonFiniteStart,
         "every individual of the initial population evaluates to +inf or NaN");
    return f;
  }
  CheckStopRules();
  return f;
}

double SolverContext::ElapsedSeconds() const {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - start_time_).count();
}

double SolverContext::Progress() const {
  double p = 0.0;
  const StopCriteria& s = options_.stop;
  if (s.max_evaluations > 0) {
    p = std::max(p, static_cast<double>(evaluations_) / static_cast<double>(s.max_evaluations));
  }
  if (s.max_iterations > 0) {
    p = std::max(p, static_cast<double>(iteration_) / s.max_iterations);
  }
  // The time limit is deliberately left out: it would make the schedule, and so the result,
  // depend on the machine's speed.
  return std::min(1.0, p);
}

void SolverContext::RecordHistory() {
  summary_.history.push_back(HistoryRecord{iteration_, evaluations_, best_f_, ElapsedSeconds()});
}

void SolverContext::Stop(TerminationReason reason, std::string message) {
  if (stopped_) return;
  stopped_ = true;
  summary_.termination = reason;
  summary_.message = std::move(message);
}

bool SolverContext::CheckStopRules() {
  if (stopped_) return false;
  const StopCriteria& s = options_.stop;
  std::ostringstream os;
  if (best_f_ <= s.target_f) {
    os << "best objective " << best_f_ << " <= target_f " << s.target_f;
    Stop(TerminationReason::kTargetReached, os.str());
  } else if (s.max_evaluations > 0 && evaluations_ >= s.max_evaluations) {
    os << evaluations_ << " evaluations, budget " << s.max_evaluations;
    Stop(TerminationReason::kBudgetExhausted, os.str());
  } else if (s.max_iterations > 0 && iteration_ >= s.max_iterations) {
    os << iteration_ << " iterations, max_iterations " << s.max_iterations;
    Stop(TerminationReason::kMaxIterations, os.str());
  } else if (s.time_limit_s > 0.0 && ElapsedSeconds() >= s.time_limit_s) {
    os << "time limit " << s.time_limit_s << " s";
    Stop(TerminationReason::kTimeLimit, os.str());
  }
  return !stopped_;
}

bool SolverContext::EndIteration(double population_best_f) {
  ++iteration_;
  RecordHistory();
  IterationRecord record{solver_name_, iteration_, evaluations_, best_f_, best_x_,
                         population_best_f, summary_.history.back().elapsed_s};
  bool stop = false;
  // Every observer sees every iteration, even when an earlier one asks to stop.
  for (Observer* observer : observers_) {
    stop = observer->OnIteration(record) == ObserverAction::kStop || stop;
  }
  if (stop) Stop(TerminationReason::kUserStop, "stopped by an observer");
  return CheckStopRules();
}

ObserverAction SolverContext::ForwardStageIteration(const IterationRecord& stage_record,
                                                    std::int64_t evaluations_offset) {
  ++iteration_;
  evaluations_ = evaluations_offset + stage_record.evaluations;
  if (!stage_record.best_x.empty()) OfferBest(stage_record.best_x, stage_record.best_f);
  RecordHistory();
  IterationRecord record = stage_record;
  record.iteration = iteration_;
  record.evaluations = evaluations_;
  record.best_f = best_f_;
  record.best_x = best_x_;
  record.elapsed_s = summary_.history.back().elapsed_s;
  bool stop = false;
  for (Observer* observer : observers_) {
    stop = observer->OnIteration(record) == ObserverAction::kStop || stop;
  }
  return stop ? ObserverAction::kStop : ObserverAction::kContinue;
}

void SolverContext::AbsorbStage(const Summary& stage, std::string_view counter_prefix) {
  std::int64_t before = 0;
  for (const Summary& s : summary_.stages) before += s.evaluations;
  evaluations_ = before + stage.evaluations;
  if (!stage.best_x.empty()) OfferBest(stage.best_x, stage.best_f);
  for (const auto& [name, count] : stage.counters) {
    summary_.counters[std::string(counter_prefix) + "." + name] += count;
  }
  summary_.stages.push_back(stage);
}

void SolverContext::SetFinalPopulation(std::vector<std::vector<double>> population,
                                       std::vector<double> f) {
  std::vector<int> order(population.size());
  std::iota(order.begin(), order.end(), 0);
  // Stable: equal values keep their population order, so the result is reproducible.
  std::stable_sort(order.begin(), order.end(), [&](int a, int b) { return f[a] < f[b]; });
  summary_.population.clear();
  summary_.population_f.clear();
  for (int i : order) {
    summary_.population.push_back(std::move(population[i]));
    summary_.population_f.push_back(f[i]);
  }
}

void SolverContext::AddCounter(std::string_view name, std::int64_t delta) {
  summary_.counters[std::string(name)] += delta;
}

}  // namespace kinetune::solvers
