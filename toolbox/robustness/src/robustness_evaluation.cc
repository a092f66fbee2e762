#include "kinetune/toolbox/robustness/robustness_evaluation.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <exception>
#include <functional>
#include <limits>
#include <mutex>
#include <optional>
#include <ostream>
#include <queue>
#include <span>
#include <thread>
#include <utility>

#include "kinetune/models/batch_rollout.h"
#include "kinetune/models/closed_loop.h"
#include "kinetune/toolbox/config/loop_builder.h"
#include "kinetune/toolbox/io/config_error.h"
#include "kinetune/toolbox/problem/perturbation_sampler.h"
#include "kinetune/toolbox/problem/tracking_metrics.h"
#include "kinetune/toolbox/study/statistics.h"

namespace kinetune::toolbox {

namespace {

using Clock = std::chrono::steady_clock;

// One run's real robot, noise, loop and (on a plant) session, drawn from (seed, sample) alone.
// The buffers are sized once for the longest path, so that preparing a run on the model
// allocates nothing.
struct RunSlot {
  explicit RunSlot(int max_horizon)
      : pose_noise(3 * static_cast<std::size_t>(max_horizon)),
        wheel_noise(2 * static_cast<std::size_t>(max_horizon)) {}
  std::vector<double> pose_noise;
  std::vector<double> wheel_noise;
  models::LoopPerturbation perturbation;
  std::optional<models::ClosedLoop<double>> loop;
  std::unique_ptr<models::PlantSession> session;
};

// The real robot's geometry and the plant's draws of a sample.
PlantRunDraw PlantDrawOf(const CaseConfig& config, const RealRobotSample& real,
                         std::uint64_t seed, bool nominal) {
  PlantRunDraw draw;
  draw.nominal = nominal;
  draw.axle_length_m = real.robot.axle_length_m;
  for (int w = 0; w < 2; ++w) {
    draw.wheel_radius_m[w] = config.robot.wheel_radius_m * real.wheel_speed_gain[w];
  }
  if (!nominal) draw.units = DrawPlantUnits(seed);
  return draw;
}

// Fills `slot` for sample `sample` of `path` (index `path_index`) and returns the batch lane
// that runs it. `nominal`: the unperturbed run (every size zero, the case's own plant).
models::BatchLane PrepareRun(const LoopBuilder<double>& path, std::size_t path_index,
                             std::span<const double> weights, const RobustnessOptions& options,
                             const RobustnessPlant* plant, int sample, bool nominal,
                             RunSlot* slot) {
  const CaseConfig& config = path.config();
  const std::uint64_t seed = SampleSeed(options.seed, sample);
  const RealRobotSample real = DrawRealRobot(options, seed, config.robot, config.initial_pose);
  slot->perturbation =
      DrawNoise(options, seed, config.timing.horizon, real, slot->pose_noise, slot->wheel_noise);
  // The controller keeps the case's (nominal) robot, as the design built it.
  slot->loop.emplace(path.Parts({.real_robot = real.robot, .initial_pose = real.initial_pose}));
  models::BatchLane lane{&*slot->loop, weights.data(), &slot->perturbation,
                         options.tube_radius_m};
  if (plant != nullptr) {
    // The plant's wheels have the real radii: its physics makes the gain.
    slot->perturbation.wheel_speed_gain = {1.0, 1.0};
    slot->session = plant->NewSession(path_index, PlantDrawOf(config, real, seed, nominal));
    lane.plant = slot->session.get();
  }
  return lane;
}

// A run's outcome from its sums: J summed in TrackingCost's order, so an unperturbed run gives
// its bits. A start outside the tube (and the swing out of a start heading away) is the
// case's, not a failure: a run leaves the tube when, once inside it, it gets out again, or
// never gets in.
RunOutcome OutcomeOf(const models::RolloutSums& sums, int horizon) {
  RunOutcome out;
  out.J = sums.error_sq * (0.5 / horizon);
  if (!sums.finite || !std::isfinite(out.J)) {
    constexpr double kInf = std::numeric_limits<double>::infinity();
    out.J = kInf;
    out.max_position_error = kInf;
    out.diverged = true;
    out.left_tube = true;
    return out;
  }
  out.max_position_error = std::sqrt(sums.max_position_sq);
  out.left_tube = sums.left_tube || !sums.entered_tube;
  return out;
}

// Runs items [0, count) on `threads` threads in blocks of `block`; `run(begin, count, slots)`
// runs one block with a worker's own slots. Stops taking blocks once `stop` is set; rethrows
// the first exception.
void ParallelBlocks(int count, int threads, int block, int max_horizon,
                    const std::atomic<bool>* stop,
                    const std::function<void(int, int, std::vector<RunSlot>&)>& run) {
  std::atomic<int> next{0};
  std::mutex failure_mutex;
  std::exception_ptr failure;
  const auto worker = [&] {
    try {
      std::vector<RunSlot> slots;
      slots.reserve(static_cast<std::size_t>(block));
      for (int i = 0; i < block; ++i) slots.emplace_back(max_horizon);
      for (int begin = next.fetch_add(block); begin < count; begin = next.fetch_add(block)) {
        if (stop != nullptr && stop->load()) break;
        run(begin, std::min(block, count - begin), slots);
      }
    } catch (...) {
      std::lock_guard<std::mutex> lock(failure_mutex);
      if (!failure) failure = std::current_exception();
      next = count;  // the others stop at their next block
    }
  };
  std::vector<std::thread> pool;
  for (int t = 1; t < std::min(threads, (count + block - 1) / block); ++t) {
    pool.emplace_back(worker);
  }
  worker();
  for (std::thread& t : pool) t.join();
  if (failure) std::rethrow_exception(failure);
}

// The values at `ranks` (ascending, 0-based) of the union of the sorted `segments`, by
// merging them: no copy of the union.
std::vector<double> UnionOrderStatistics(const std::vector<std::span<const double>>& segments,
                                         const std::vector<std::size_t>& ranks) {
  using Head = std::pair<double, std::size_t>;  // value, segment
  std::priority_queue<Head, std::vector<Head>, std::greater<>> heap;
  std::vector<std::size_t> at(segments.size(), 0);
  for (std::size_t s = 0; s < segments.size(); ++s) {
    if (!segments[s].empty()) heap.push({segments[s][0], s});
  }
  std::vector<double> out;
  std::size_t rank = 0;
  for (std::size_t next = 0; next < ranks.size() && !heap.empty(); ++rank) {
    const auto [value, s] = heap.top();
    heap.pop();
    while (next < ranks.size() && ranks[next] == rank) {
      out.push_back(value);
      ++next;
    }
    if (++at[s] < segments[s].size()) heap.push({segments[s][at[s]], s});
  }
  return out;
}

}  // namespace

void RunCollector::Add(std::size_t path, int sample, const RunOutcome& run) {
  if (runs_.size() <= path) runs_.resize(path + 1);
  if (static_cast<int>(runs_[path].size()) != sample) {
    throw std::logic_error("RunCollector: runs out of order");
  }
  runs_[path].push_back(run);
}

RobustnessResult EvaluateRobustness(const std::vector<CaseConfig>& cases,
                                    const std::vector<double>& weights,
                                    const RobustnessOptions& options, std::ostream* progress) {
  return EvaluateRobustness(cases, weights, options, RobustnessRunOptions{.progress = progress});
}

RobustnessResult EvaluateRobustness(const std::vector<CaseConfig>& cases,
                                    const std::vector<double>& weights,
                                    const RobustnessOptions& options,
                                    const RobustnessRunOptions& run) {
  options.ValidateFor(cases.size());
  if (cases.empty()) throw ConfigError("robustness: no cases to evaluate");
  const RobustnessPlant* plant = run.plant;
  if (plant != nullptr && !plant->Perturbable() &&
      (!options.plant.IsNone() || options.axle_length_error > 0 ||
       options.wheel_radius_error > 0)) {
    throw ConfigError("--plant " + plant->Name() + ": a user's MJCF file cannot be perturbed; "
                      "--axle-error, --wheel-radius-error and the plant's spreads must be 0 "
                      "(or use a plant JSON, whose robot kinetune generates)");
  }
  const auto start = Clock::now();
  RobustnessResult result;
  result.options = options;
  if (plant != nullptr) result.plant = plant->Describe();
  std::vector<LoopBuilder<double>> builders;
  builders.reserve(cases.size());
  int max_horizon = 0;
  for (const CaseConfig& c : cases) {
    const LoopBuilder<double>& builder = builders.emplace_back(c);
    const auto nominal = builder.Share();
    if (static_cast<int>(weights.size()) != nominal->NumParameters()) {
      throw ConfigError("robustness: the weights hold " + std::to_string(weights.size()) +
                        " numbers; the " + std::string(nominal->controller().Name()) +
                        " controller of case '" + c.name + "' needs " +
                        std::to_string(nominal->NumParameters()));
    }
    PathRobustness path;
    path.config = c;
    path.model_J = TrackingCost<double>(*nominal, weights);
    path.nominal_J = path.model_J;
    result.paths.push_back(std::move(path));
    max_horizon = std::max(max_horizon, c.timing.horizon);
  }
  const unsigned hardware = std::max(1u, std::thread::hardware_concurrency());
  const int threads = options.jobs > 0 ? options.jobs : static_cast<int>(hardware);
  const int paths = static_cast<int>(cases.size());
  // A plant's runs go one at a time (it has no lanes); the model's in blocks that fill the
  // batch kernel's widest chunk (two SIMD vectors of lanes).
  const int block = plant != nullptr ? 1 : 2 * models::BatchRolloutLanes();

  // The unperturbed runs: every size zero; on a plant, the case's own plant.
  RobustnessOptions unperturbed = options;
  static_cast<PerturbationSizes&>(unperturbed) = PerturbationSizes::Nominal();
  ParallelBlocks(paths, plant != nullptr ? threads : 1, 1, max_horizon, run.stop_flag,
                 [&](int begin, int, std::vector<RunSlot>& slots) {
                   const models::BatchLane lane =
                       PrepareRun(builders[begin], begin, weights, unperturbed, plant, 0, true,
                                  &slots[0]);
                   PathRobustness& path = result.paths[begin];
                   path.nominal = OutcomeOf(models::RunRolloutSums(lane),
                                            path.config.timing.horizon);
                   if (plant != nullptr) path.nominal_J = path.nominal.J;
                 });
  if (run.stop_flag != nullptr && run.stop_flag->load()) throw RobustnessInterrupted();

  const int samples = options.samples;
  const std::int64_t total = static_cast<std::int64_t>(paths) * samples;
  result.sorted_J.resize(static_cast<std::size_t>(total));
  std::vector<int> diverged(cases.size(), 0), left(cases.size(), 0);
  // Chunks of runs: the workers fill a chunk's outcomes in any order, then this thread hands
  // them to the sink in order. A chunk is a few seconds of work on a plant, a fraction of a
  // second on the model.
  const int chunk = plant != nullptr ? std::max(8, 4 * threads) : 256 * block;
  std::vector<RunOutcome> outcomes(static_cast<std::size_t>(chunk));
  std::atomic<std::int64_t> done{0};
  std::mutex progress_mutex;
  auto last_report = start;
  for (std::int64_t chunk_begin = 0; chunk_begin < total; chunk_begin += chunk) {
    const int count = static_cast<int>(std::min<std::int64_t>(chunk, total - chunk_begin));
    ParallelBlocks(count, threads, block, max_horizon, run.stop_flag,
                   [&](int begin, int n, std::vector<RunSlot>& slots) {
      models::BatchLane lanes[2 * models::kBatchRolloutMaxLanes];
      models::RolloutSums sums[2 * models::kBatchRolloutMaxLanes];
      for (int r = 0; r < n; ++r) {
        const std::int64_t i = chunk_begin + begin + r;
        const int p = static_cast<int>(i / samples);
        lanes[r] = PrepareRun(builders[p], p, weights, options, plant,
                              static_cast<int>(i % samples), false, &slots[r]);
      }
      models::RunRolloutBatch(std::span(lanes, n), std::span(sums, n));
      for (int r = 0; r < n; ++r) {
        const std::int64_t i = chunk_begin + begin + r;
        outcomes[begin + r] =
            OutcomeOf(sums[r], result.paths[i / samples].config.timing.horizon);
        slots[r].session.reset();
      }
      const std::int64_t finished = done += n;
      if (run.progress != nullptr) {
        // A line a second at most: short evaluations stay quiet.
        std::lock_guard<std::mutex> lock(progress_mutex);
        const auto now = Clock::now();
        if (now - last_report >= std::chrono::seconds(1)) {
          last_report = now;
          const double elapsed = std::chrono::duration<double>(now - start).count();
          const double left_s = elapsed / finished * (total - finished);
          *run.progress << "kinetune robustness: " << finished << "/" << total << " runs, "
                        << std::lround(elapsed) << " s, about " << std::lround(left_s)
                        << " s left\n";
        }
      }
    });
    if (run.stop_flag != nullptr && run.stop_flag->load()) throw RobustnessInterrupted();
    for (int r = 0; r < count; ++r) {
      const std::int64_t i = chunk_begin + r;
      const std::size_t p = static_cast<std::size_t>(i / samples);
      const RunOutcome& o = outcomes[r];
      result.sorted_J[static_cast<std::size_t>(i)] = o.J;
      diverged[p] += o.diverged ? 1 : 0;
      left[p] += o.left_tube ? 1 : 0;
      if (run.runs != nullptr) run.runs->Add(p, static_cast<int>(i % samples), o);
    }
  }

  std::vector<std::span<const double>> segments;
  int all_diverged = 0, all_left = 0;
  for (std::size_t p = 0; p < cases.size(); ++p) {
    const auto first = result.sorted_J.begin() + static_cast<std::ptrdiff_t>(p * samples);
    std::sort(first, first + samples);
    segments.emplace_back(&*first, static_cast<std::size_t>(samples));
    result.paths[p].stats = SummariseSorted(segments.back(), diverged[p], left[p]);
    all_diverged += diverged[p];
    all_left += left[p];
  }
  // Over all runs: the order statistics the quantiles read, from the sorted paths merged.
  const QuantileRanks median = RanksOfQuantile(static_cast<std::size_t>(total), 0.5);
  const QuantileRanks p95 = RanksOfQuantile(static_cast<std::size_t>(total), 0.95);
  std::vector<std::size_t> ranks = {median.lo, median.hi, p95.lo, p95.hi};
  std::sort(ranks.begin(), ranks.end());
  const std::vector<double> at = UnionOrderStatistics(segments, ranks);
  const auto value = [&](std::size_t rank) {
    return at[static_cast<std::size_t>(std::find(ranks.begin(), ranks.end(), rank) -
                                       ranks.begin())];
  };
  RunStatistics& overall = result.overall;
  overall.runs = static_cast<int>(total);
  overall.median_J = QuantileOf(value(median.lo), value(median.hi), median.w);
  overall.p95_J = QuantileOf(value(p95.lo), value(p95.hi), p95.w);
  overall.worst_J = -std::numeric_limits<double>::infinity();
  for (const std::span<const double>& s : segments) {
    overall.worst_J = std::max(overall.worst_J, s.back());
  }
  overall.diverged_fraction = static_cast<double>(all_diverged) / overall.runs;
  overall.left_tube_fraction = static_cast<double>(all_left) / overall.runs;
  result.wall_time_s = std::chrono::duration<double>(Clock::now() - start).count();
  return result;
}

}  // namespace kinetune::toolbox
