#include "kinetune/toolbox/problem/rollout_speed.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <random>
#include <string>
#include <thread>

#include "kinetune/models/batch_rollout.h"
#include "kinetune/toolbox/io/config_error.h"
#include "kinetune/toolbox/io/version.h"
#include "kinetune/toolbox/problem/tracking_problem.h"

namespace kinetune::toolbox {

namespace {

using Clock = std::chrono::steady_clock;

double Median(std::vector<double> values) {
  std::sort(values.begin(), values.end());
  const std::size_t n = values.size();
  return n % 2 == 1 ? values[n / 2] : 0.5 * (values[n / 2 - 1] + values[n / 2]);
}

// Repeats `call` (which rolls out `rollouts` candidates) for at least `seconds`; ns per
// rollout step per candidate.
template <typename Call>
double TimeBlock(Call&& call, int rollouts, int steps, double seconds) {
  const auto start = Clock::now();
  std::int64_t calls = 0;
  double elapsed = 0;
  do {
    call();
    ++calls;
    elapsed = std::chrono::duration<double>(Clock::now() - start).count();
  } while (elapsed < seconds);
  return 1e9 * elapsed / (static_cast<double>(calls) * rollouts * steps);
}

}  // namespace

nlohmann::json MeasureRolloutSpeed(const CaseConfig& config, const RolloutSpeedOptions& options) {
  if (options.batch_sizes.empty()) throw ConfigError("bench: batch sizes: give at least one");
  for (int size : options.batch_sizes) {
    if (size < 1 || size > 4096) {
      throw ConfigError("bench: batch size " + std::to_string(size) + "; must be in [1, 4096]");
    }
  }
  if (options.repetitions < 1 || options.repetitions > 1000) {
    throw ConfigError("bench: repetitions = " + std::to_string(options.repetitions) +
                      "; must be in [1, 1000]");
  }
  if (!(options.round_seconds > 0) || options.round_seconds > 60) {
    throw ConfigError("bench: round_seconds must be in (0, 60]");
  }
  const TrackingProblem problem(config);
  const std::vector<int>& sizes = options.batch_sizes;
  const int largest = *std::max_element(sizes.begin(), sizes.end());
  const solvers::Bounds box = problem.GetBounds();
  std::mt19937_64 rng(1);
  std::uniform_real_distribution<double> unit(-0.1, 0.1);
  std::vector<std::vector<double>> candidates(static_cast<std::size_t>(largest));
  std::vector<const double*> points;
  for (auto& x : candidates) {
    for (int i = 0; i < problem.Dimension(); ++i) {
      x.push_back(0.5 * (box.lower[i] + box.upper[i]) + unit(rng) * (box.upper[i] - box.lower[i]));
    }
    points.push_back(x.data());
  }
  std::vector<double> values(static_cast<std::size_t>(largest));
  const int steps = config.timing.horizon;
  double sink = 0;
  std::size_t next = 0;
  const auto single = [&] {
    sink += problem.Evaluate(candidates[next]);
    next = (next + 1) % candidates.size();
  };
  const auto batch = [&](int size) {
    return [&, size] {
      problem.EvaluateBatch(std::span<const double* const>(points.data(), size),
                            std::span<double>(values.data(), size));
      sink += values[0];
    };
  };
  // A short warm-up round, then the timed ones.
  std::vector<std::vector<double>> rounds(sizes.size() + 1);
  for (int r = 0; r <= options.repetitions; ++r) {
    const double seconds = r == 0 ? 0.2 * options.round_seconds : options.round_seconds;
    const double t_single = TimeBlock(single, 1, steps, seconds);
    if (r > 0) rounds[0].push_back(t_single);
    for (std::size_t s = 0; s < sizes.size(); ++s) {
      const double t = TimeBlock(batch(sizes[s]), sizes[s], steps, seconds);
      if (r > 0) rounds[s + 1].push_back(t);
    }
  }
  const double single_ns = Median(rounds[0]);
  nlohmann::json out = {
      {"case", config.name},
      {"integrator", config.integrator},
      {"horizon", steps},
      {"dimension", problem.Dimension()},
      {"single", {{"ns_per_step", single_ns}}},
      {"batch", nlohmann::json::array()},
      {"isa", models::BatchRolloutIsa()},
      {"lanes", models::BatchRolloutLanes()},
      {"repetitions", options.repetitions},
      {"threads", 1},
      {"hardware_threads", std::thread::hardware_concurrency()},
      {"version", kVersion},
  };
  for (std::size_t s = 0; s < sizes.size(); ++s) {
    const double ns = Median(rounds[s + 1]);
    out["batch"].push_back(
        {{"size", sizes[s]}, {"ns_per_step_per_candidate", ns}, {"speedup", single_ns / ns}});
  }
  // The timed calls' results are used, so that none is optimised away; they stay finite.
  out["values_finite"] = std::isfinite(sink);
  return out;
}

}  // namespace kinetune::toolbox
