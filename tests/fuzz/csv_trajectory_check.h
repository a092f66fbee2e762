#pragma once
// Fuzzes SampledTrajectory::FromCsvFile (user reference paths, rows t,x,y,theta). Promise
// under test: a trajectory or std::invalid_argument naming the line, nothing else; an accepted
// trajectory answers At() at its samples' times with their (finite) poses.

#include <cmath>
#include <exception>
#include <optional>
#include <stdexcept>

#include "fuzz_contract.h"
#include "kinetune/models/sampled_trajectory.h"

namespace kinetune::fuzz {

/// Throws ContractViolation when the input breaks a promise; returns otherwise.
inline void CheckCsvTrajectoryInput(const std::uint8_t* data, std::size_t size) {
  const std::string path = WriteInput(data, size, ".csv");
  std::optional<models::SampledTrajectory> trajectory;
  try {
    trajectory.emplace(models::SampledTrajectory::FromCsvFile(path));
  } catch (const std::invalid_argument&) {
    return;
  } catch (const std::exception& e) {
    Violation(std::string("FromCsvFile threw something else: ") + e.what());
  }
  const auto& samples = trajectory->samples();
  for (std::size_t i = 0; i < samples.size(); ++i) {
    models::ReferenceSample r;
    try {
      r = trajectory->At(samples[i].t_s);
    } catch (const std::exception& e) {
      Violation(std::string("At(sample time) threw: ") + e.what());
    }
    if (!std::isfinite(r.pose.x) || !std::isfinite(r.pose.y) || !std::isfinite(r.pose.theta)) {
      Violation("At(t_" + std::to_string(i) + ") is not a finite pose");
    }
    // Sample i starts interval i (interpolation weight 0: exact); the last one ends the last
    // interval (weight 1: exact up to the rounding of a + (b - a)).
    const bool last = i + 1 == samples.size();
    const models::Pose<double>& q = samples[i].pose;
    const models::Pose<double>& p = samples[last ? i - 1 : i].pose;
    auto off = [&](double got, double want, double other) {
      return last ? std::abs(got - want) > 4e-16 * (std::abs(want) + std::abs(other))
                  : got != want;
    };
    if (off(r.pose.x, q.x, p.x) || off(r.pose.y, q.y, p.y) || off(r.pose.theta, q.theta, p.theta)) {
      Violation("At(t_" + std::to_string(i) + ") is not sample " + std::to_string(i) + "'s pose");
    }
  }
}

}  // namespace kinetune::fuzz
