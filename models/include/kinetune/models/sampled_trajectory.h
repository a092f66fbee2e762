#pragma once
// A user-defined reference given by samples (t, x, y, theta), e.g. from a CSV file.
// Between samples the pose is interpolated linearly (heading unwrapped first, so a jump of
// 2 pi between samples is not a spin); the feedforward twist is the slope of that
// interpolation on the enclosing interval (speed along the chord, signed by the heading).

#include <string>
#include <vector>

#include "kinetune/models/trajectory.h"

namespace kinetune::models {

struct TimedPose {
  double t_s;
  Pose<double> pose;
};

class SampledTrajectory final : public Trajectory {
 public:
  /// Needs >= 2 samples with finite values and strictly increasing times.
  /// Throws std::invalid_argument naming the offending sample.
  SampledTrajectory(std::string name, std::vector<TimedPose> samples);

  /// Reads "t,x,y,theta" rows (an optional header line, '#' comments and blank lines are
  /// skipped). Errors name the file and line.
  static SampledTrajectory FromCsvFile(const std::string& path);

  std::string Name() const override { return name_; }
  ReferenceSample At(double t_s) const override;
  double StartTime() const override { return samples_.front().t_s; }
  double EndTime() const override { return samples_.back().t_s; }
  const std::vector<TimedPose>& samples() const { return samples_; }

 private:
  std::string name_;
  std::vector<TimedPose> samples_;
};

/// The CSV text FromCsvFile reads back: a header "t,x,y,theta", then `path` sampled every
/// step_s from t = 0 to duration_s (the last row at duration_s exactly), 17 significant digits.
/// `path` must cover [0, duration_s]; step_s > 0.
std::string SampleAsCsv(const Trajectory& path, double duration_s, double step_s);

}  // namespace kinetune::models
