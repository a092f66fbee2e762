#include "kinetune/toolbox/problem/perturbation_sampler.h"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <stdexcept>

#include "kinetune/models/libm_sincos.h"

namespace kinetune::toolbox {

namespace {

// Stream tags, mixed into a sample's seed: one engine per kind of perturbation.
constexpr std::uint64_t kRobotStream = 1;
constexpr std::uint64_t kPoseNoiseStream = 2;
constexpr std::uint64_t kWheelNoiseStream = 3;
constexpr std::uint64_t kPlantStream = 4;

solvers::Rng StreamOf(std::uint64_t sample_seed, std::uint64_t stream) {
  return solvers::Rng(solvers::MixSeed(sample_seed ^ solvers::MixSeed(stream)));
}

double Symmetric(solvers::Rng& rng, double half_width) {
  return solvers::Uniform(rng, -half_width, half_width);
}

// Box-Muller's polar form of one pair of deviates: (r cos(angle), r sin(angle)).
void DrawPolar(solvers::Rng& rng, double* radius, double* angle) {
  const double u1 = 1.0 - solvers::Uniform01(rng);  // (0, 1]: log(u1) is finite
  const double u2 = solvers::Uniform01(rng);
  *radius = std::sqrt(-2.0 * std::log(u1));
  *angle = 2.0 * std::numbers::pi * u2;
}

}  // namespace

void StandardNormalPair(solvers::Rng& rng, double* z0, double* z1) {
  double r = 0, angle = 0;
  DrawPolar(rng, &r, &angle);
  *z0 = r * std::cos(angle);
  *z1 = r * std::sin(angle);
}

void FillNormal(solvers::Rng& rng, double sigma, std::span<double> out) {
  // StandardNormalPair's draws and arithmetic, pair after pair, with the cosines and sines of a
  // block of pairs computed together by SinCosAsLibm (libm's bits, in SIMD lanes): libm's
  // sin and cos were most of a robustness run's sampling.
  constexpr std::size_t kBlock = 64;  // pairs
  double radius[kBlock], angle[kBlock], sin[kBlock], cos[kBlock];
  const std::size_t pairs = (out.size() + 1) / 2;
  for (std::size_t begin = 0; begin < pairs; begin += kBlock) {
    const std::size_t count = std::min(kBlock, pairs - begin);
    for (std::size_t i = 0; i < count; ++i) DrawPolar(rng, &radius[i], &angle[i]);
    models::SinCosAsLibm(std::span(angle, count), std::span(sin, count), std::span(cos, count));
    for (std::size_t i = 0; i < count; ++i) {
      const std::size_t at = 2 * (begin + i);
      out[at] = radius[i] * cos[i] * sigma;
      if (at + 1 < out.size()) out[at + 1] = radius[i] * sin[i] * sigma;
    }
  }
}

std::uint64_t SampleSeed(std::uint64_t seed, int index) {
  return solvers::MixSeed(solvers::MixSeed(seed) + static_cast<std::uint64_t>(index));
}

RealRobotSample DrawRealRobot(const PerturbationSizes& sizes, std::uint64_t sample_seed,
                              const models::DiffDriveParams& robot,
                              const models::Pose<double>& start) {
  solvers::Rng rng = StreamOf(sample_seed, kRobotStream);
  // Always the same six draws in the same order, so a zero size leaves the others' values.
  const double axle = Symmetric(rng, sizes.axle_length_error);
  const double right = Symmetric(rng, sizes.wheel_radius_error);
  const double left = Symmetric(rng, sizes.wheel_radius_error);
  const double dx = Symmetric(rng, sizes.position_offset_m);
  const double dy = Symmetric(rng, sizes.position_offset_m);
  const double dtheta = Symmetric(rng, sizes.heading_offset_rad);
  RealRobotSample real;
  real.robot = robot;
  real.robot.axle_length_m = robot.axle_length_m * (1.0 + axle);
  // The wheel radius enters only through the gain: the controller converts its commands to
  // wheel turn rates with the nominal radius, and the real wheel turns them at its own.
  real.wheel_speed_gain = {1.0 + right, 1.0 + left};
  real.initial_pose = {start.x + dx, start.y + dy, start.theta + dtheta};
  return real;
}

std::array<double, 4> DrawPlantUnits(std::uint64_t sample_seed) {
  solvers::Rng rng = StreamOf(sample_seed, kPlantStream);
  std::array<double, 4> units{};
  for (double& u : units) u = Symmetric(rng, 1.0);
  return units;
}

models::LoopPerturbation DrawNoise(const PerturbationSizes& sizes, std::uint64_t sample_seed,
                                   int horizon, const RealRobotSample& real,
                                   std::span<double> pose_noise,
                                   std::span<double> wheel_noise) {
  const std::size_t steps = static_cast<std::size_t>(horizon);
  if (pose_noise.size() < 3 * steps || wheel_noise.size() < 2 * steps) {
    throw std::invalid_argument("DrawNoise: noise buffers too small for the horizon");
  }
  models::LoopPerturbation p;
  p.wheel_speed_gain = real.wheel_speed_gain;
  if (sizes.pose_noise_position_m > 0 || sizes.pose_noise_heading_rad > 0) {
    solvers::Rng rng = StreamOf(sample_seed, kPoseNoiseStream);
    const std::span<double> used = pose_noise.first(3 * steps);
    FillNormal(rng, 1.0, used);
    for (std::size_t k = 0; k < steps; ++k) {
      used[3 * k] *= sizes.pose_noise_position_m;
      used[3 * k + 1] *= sizes.pose_noise_position_m;
      used[3 * k + 2] *= sizes.pose_noise_heading_rad;
    }
    p.pose_noise = used;
  }
  if (sizes.wheel_speed_noise_mps > 0) {
    solvers::Rng rng = StreamOf(sample_seed, kWheelNoiseStream);
    const std::span<double> used = wheel_noise.first(2 * steps);
    FillNormal(rng, sizes.wheel_speed_noise_mps, used);
    p.wheel_speed_noise = used;
  }
  return p;
}

}  // namespace kinetune::toolbox
