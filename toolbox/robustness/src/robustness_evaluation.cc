#include "kinetune/toolbox/robustness/robustness_evaluation.h"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <exception>
#include <limits>
#include <memory>
#include <mutex>
#include <optional>
#include <span>
#include <ostream>
#include <thread>

#include "kinetune/models/batch_rollout.h"
#include "kinetune/models/closed_loop.h"
#include "kinetune/toolbox/config/loop_builder.h"
#include "kinetune/toolbox/io/config_error.h"
#include "kinetune/toolbox/problem/tracking_metrics.h"
#include "kinetune/toolbox/problem/perturbation_sampler.h"

namespace kinetune::toolbox {

namespace {


// One run's real robot, noise and loop, drawn from (seed, sample) alone. The buffers are
// sized once for the longest path, so that preparing a run allocates nothing.
struct RunSlot {
  explicit RunSlot(int max_horizon)
      : pose_noise(3 * static_cast<std::size_t>(max_horizon)),
        wheel_noise(2 * static_cast<std::size_t>(max_horizon)) {}
  std::vector<double> pose_noise;
  std::vector<double> wheel_noise;
  models::LoopPerturbation perturbation;
  std::optional<models::ClosedLoop<double>> loop;
};

// Fills `slot` for sample `sample` of `path` and returns the batch lane that runs it.
models::BatchLane PrepareRun(const LoopBuilder<double>& path, std::span<const double> weights,
                             const RobustnessOptions& options, int sample, RunSlot* slot) {
  const CaseConfig& config = path.config();
  const std::uint64_t seed = SampleSeed(options.seed, sample);
  const RealRobotSample real = DrawRealRobot(options, seed, config.robot, config.initial_pose);
  slot->perturbation =
      DrawNoise(options, seed, config.timing.horizon, real, slot->pose_noise, slot->wheel_noise);
  // The controller keeps the case's (nominal) robot, as the design built it.
  slot->loop.emplace(path.Parts({.real_robot = real.robot, .initial_pose = real.initial_pose}));
  return {&*slot->loop, weights.data(), &slot->perturbation, options.tube_radius_m};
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

}  // namespace

RobustnessResult EvaluateRobustness(const std::vector<CaseConfig>& cases,
                                    const std::vector<double>& weights,
                                    const RobustnessOptions& options, std::ostream* progress) {
  options.Validate();
  if (cases.empty()) throw ConfigError("robustness: no cases to evaluate");
  const auto start = std::chrono::steady_clock::now();
  RobustnessResult result;
  result.options = options;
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
    path.nominal_J = TrackingCost<double>(*nominal, weights);
    path.runs.resize(static_cast<std::size_t>(options.samples));
    result.paths.push_back(std::move(path));
    max_horizon = std::max(max_horizon, c.timing.horizon);
  }
  RobustnessOptions unperturbed = options;
  static_cast<PerturbationSizes&>(unperturbed) = PerturbationSizes::Nominal();
  {
    RunSlot slot(max_horizon);
    for (std::size_t i = 0; i < cases.size(); ++i) {
      const models::BatchLane lane = PrepareRun(builders[i], weights, unperturbed, 0, &slot);
      result.paths[i].nominal =
          OutcomeOf(models::RunRolloutSums(lane), result.paths[i].config.timing.horizon);
    }
  }

  const int samples = options.samples;
  const int total = static_cast<int>(cases.size()) * samples;
  const unsigned hardware = std::max(1u, std::thread::hardware_concurrency());
  const int threads = std::min(total, options.jobs > 0 ? options.jobs : static_cast<int>(hardware));
  std::atomic<int> next{0};
  std::atomic<int> done{0};
  std::mutex progress_mutex;
  std::exception_ptr failure;
  const int report_every = std::max(1, total / 100);
  auto last_report = start;
  // Runs go to threads in blocks that fill the batch kernel's widest chunk (two SIMD vectors
  // of lanes): the Monte Carlo's runs are independent rollouts, the case the lanes are for.
  const int block = 2 * models::BatchRolloutLanes();
  const auto worker = [&] {
    try {
      std::vector<RunSlot> slots(static_cast<std::size_t>(block), RunSlot(max_horizon));
      std::vector<models::BatchLane> lanes(static_cast<std::size_t>(block));
      std::vector<models::RolloutSums> sums(static_cast<std::size_t>(block));
      for (int begin = next.fetch_add(block); begin < total; begin = next.fetch_add(block)) {
        const int count = std::min(block, total - begin);
        for (int r = 0; r < count; ++r) {
          const int i = begin + r;
          lanes[r] = PrepareRun(builders[i / samples], weights, options, i % samples, &slots[r]);
        }
        models::RunRolloutBatch(std::span(lanes.data(), count), std::span(sums.data(), count));
        for (int r = 0; r < count; ++r) {
          const int i = begin + r;
          PathRobustness& path = result.paths[i / samples];
          path.runs[i % samples] = OutcomeOf(sums[r], path.config.timing.horizon);
        }
        const int finished = done += count;
        if (progress != nullptr && finished / report_every != (finished - count) / report_every) {
          // A line a second at most: short evaluations stay quiet.
          std::lock_guard<std::mutex> lock(progress_mutex);
          const auto now = std::chrono::steady_clock::now();
          if (now - last_report >= std::chrono::seconds(1)) {
            last_report = now;
            *progress << "kinetune robustness: " << finished << "/" << total << " runs\n";
          }
        }
      }
    } catch (...) {
      std::lock_guard<std::mutex> lock(progress_mutex);
      if (!failure) failure = std::current_exception();
      next = total;  // the others stop at their next run
    }
  };
  std::vector<std::thread> pool;
  for (int t = 1; t < threads; ++t) pool.emplace_back(worker);
  worker();
  for (std::thread& t : pool) t.join();
  if (failure) std::rethrow_exception(failure);

  std::vector<RunOutcome> all;
  all.reserve(static_cast<std::size_t>(total));
  for (PathRobustness& p : result.paths) {
    p.stats = Summarise(p.runs);
    all.insert(all.end(), p.runs.begin(), p.runs.end());
  }
  result.overall = Summarise(all);
  result.wall_time_s =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return result;
}

}  // namespace kinetune::toolbox
