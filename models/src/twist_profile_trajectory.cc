#include "kinetune/models/twist_profile_trajectory.h"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <stdexcept>

#include "checks.h"

namespace kinetune::models {

namespace {

constexpr int kMaxTerms = 64;
constexpr double kMaxDuration = 1e5;
// Simpson's rule on 10 ms cells: the position error is below 1e-12 m for the speeds and turn
// rates of a wheeled robot (checked against circles in the tests), far under any tracking
// error; at most 1e5 cells keep the table small for long paths.
constexpr double kCell = 0.01;
constexpr int kMaxCells = 100'000;

bool CheckTerms(std::string* error, const std::string& field, const std::vector<SineTerm>& terms) {
  if (terms.size() > kMaxTerms) {
    return internal::Reject(error, field + " (count)", static_cast<double>(terms.size()),
                            "at most " + std::to_string(kMaxTerms) + " terms");
  }
  for (std::size_t i = 0; i < terms.size(); ++i) {
    const SineTerm& s = terms[i];
    const std::string at = field + "[" + std::to_string(i) + "]";
    if (!internal::CheckFinite(error, at + ".amplitude", s.amplitude) ||
        !internal::CheckPositive(error, at + ".period_s", s.period_s) ||
        !internal::CheckFinite(error, at + ".phase_rad", s.phase_rad) ||
        !internal::CheckFinite(error, at + ".start_s", s.start_s)) {
      return false;
    }
    if (std::isnan(s.end_s) || !(s.end_s >= s.start_s)) {
      return internal::Reject(error, at + ".end_s", s.end_s, "a number >= start_s (or absent)");
    }
  }
  return true;
}

double SumAt(const std::vector<SineTerm>& terms, double t_s) {
  double sum = 0.0;
  for (const SineTerm& s : terms) sum += s.At(t_s);
  return sum;
}

}  // namespace

double SineTerm::At(double t_s) const {
  if (t_s < start_s || t_s > end_s) return 0.0;
  return amplitude * std::sin(2 * std::numbers::pi * (t_s - start_s) / period_s + phase_rad);
}

double SineTerm::IntegralTo(double t_s) const {
  const double from = std::max(start_s, 0.0);
  const double to = std::min(t_s, end_s);
  if (!(to > from)) return 0.0;
  const double k = 2 * std::numbers::pi / period_s;
  return amplitude / k *
         (std::cos(k * (from - start_s) + phase_rad) - std::cos(k * (to - start_s) + phase_rad));
}

bool TwistProfileParams::IsValid(std::string* error) const {
  if (!internal::CheckFinite(error, "trajectory.start.x_m", start.x) ||
      !internal::CheckFinite(error, "trajectory.start.y_m", start.y) ||
      !internal::CheckFinite(error, "trajectory.start.theta_rad", start.theta) ||
      !internal::CheckPositive(error, "trajectory.duration_s", duration_s) ||
      !internal::CheckFinite(error, "trajectory.speed_mps", speed_mps) ||
      !internal::CheckFinite(error, "trajectory.turn_rate_radps", turn_rate_radps) ||
      !CheckTerms(error, "trajectory.speed_terms", speed_terms) ||
      !CheckTerms(error, "trajectory.turn_rate_terms", turn_rate_terms)) {
    return false;
  }
  if (duration_s > kMaxDuration) {
    return internal::Reject(error, "trajectory.duration_s", duration_s, "at most 1e5 (s)");
  }
  double swing = 0.0;
  for (const SineTerm& s : speed_terms) swing += std::abs(s.amplitude);
  if (!(speed_mps >= swing)) {
    return internal::Reject(error, "trajectory.speed_mps", speed_mps,
                            ">= the sum of |speed_terms amplitudes| (" + std::to_string(swing) +
                                "), so that the reference never drives backwards");
  }
  return true;
}

TwistProfileTrajectory::TwistProfileTrajectory(TwistProfileParams params)
    : params_(internal::ValidatedOrThrow(params)) {
  const int cells = std::clamp(static_cast<int>(std::ceil(params_.duration_s / kCell)), 1,
                               kMaxCells);
  step_s_ = params_.duration_s / cells;
  table_x_.resize(cells + 1);
  table_y_.resize(cells + 1);
  table_x_[0] = params_.start.x;
  table_y_[0] = params_.start.y;
  for (int i = 0; i < cells; ++i) {
    table_x_[i + 1] = table_x_[i];
    table_y_[i + 1] = table_y_[i];
    Advance(i * step_s_, (i + 1) * step_s_, table_x_[i + 1], table_y_[i + 1]);
  }
}

double TwistProfileTrajectory::Speed(double t_s) const {
  return params_.speed_mps + SumAt(params_.speed_terms, t_s);
}

double TwistProfileTrajectory::Heading(double t_s) const {
  double heading = params_.start.theta + params_.turn_rate_radps * t_s;
  for (const SineTerm& s : params_.turn_rate_terms) heading += s.IntegralTo(t_s);
  return heading;
}

Pose<double> TwistProfileTrajectory::PoseAt(double t_s) const {
  const int cell = std::clamp(static_cast<int>(t_s / step_s_), 0,
                              static_cast<int>(table_x_.size()) - 1);
  double x = table_x_[cell], y = table_y_[cell];
  Advance(cell * step_s_, t_s, x, y);
  return {x, y, Heading(t_s)};
}

void TwistProfileTrajectory::Advance(double t0, double t1, double& x, double& y) const {
  const double h = t1 - t0;
  if (!(h > 0)) return;
  const auto vx = [this](double t) { return Speed(t) * std::cos(Heading(t)); };
  const auto vy = [this](double t) { return Speed(t) * std::sin(Heading(t)); };
  const double tm = t0 + h / 2;
  x += h / 6 * (vx(t0) + 4 * vx(tm) + vx(t1));
  y += h / 6 * (vy(t0) + 4 * vy(tm) + vy(t1));
}

ReferenceSample TwistProfileTrajectory::At(double t_s) const {
  ReferenceSample r;
  r.pose = PoseAt(t_s);
  r.twist = {Speed(t_s), params_.turn_rate_radps + SumAt(params_.turn_rate_terms, t_s)};
  return r;
}

}  // namespace kinetune::models
