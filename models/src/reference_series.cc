#include "kinetune/models/reference_series.h"

#include <cmath>
#include <sstream>
#include <stdexcept>

namespace kinetune::models {

std::string ToString(HeadingMode mode) {
  switch (mode) {
    case HeadingMode::kAnalytic: return "analytic";
    case HeadingMode::kFdBackward: return "fd_backward";
    case HeadingMode::kFdForward: return "fd_forward";
    case HeadingMode::kFdCentral: return "fd_central";
  }
  return "unknown";
}

HeadingMode HeadingModeFromString(const std::string& name) {
  for (HeadingMode mode : {HeadingMode::kAnalytic, HeadingMode::kFdBackward,
                           HeadingMode::kFdForward, HeadingMode::kFdCentral}) {
    if (ToString(mode) == name) return mode;
  }
  throw std::invalid_argument("heading = \"" + name +
                              "\"; must be one of: analytic, fd_backward, fd_forward, fd_central");
}

std::vector<ReferenceSample> SampleReference(const Trajectory& trajectory, double dt_s, int count,
                                             HeadingMode heading) {
  if (!(dt_s > 0) || !std::isfinite(dt_s)) {
    throw std::invalid_argument("dt_s must be a finite number > 0");
  }
  const double first = 0.0;
  const double last = (count - 1) * dt_s;
  if (first < trajectory.StartTime() || last > trajectory.EndTime()) {
    std::ostringstream os;
    os << "trajectory '" << trajectory.Name() << "' covers [" << trajectory.StartTime() << ", "
       << trajectory.EndTime() << "] s; the horizon needs [" << first << ", " << last << "] s";
    throw std::invalid_argument(os.str());
  }
  auto defined = [&](double t) { return t >= trajectory.StartTime() && t <= trajectory.EndTime(); };

  std::vector<ReferenceSample> samples;
  samples.reserve(count);
  for (int k = 0; k < count; ++k) {
    const double t = k * dt_s;
    ReferenceSample r = trajectory.At(t);
    if (heading != HeadingMode::kAnalytic) {
      // One-sided differences stand in where the path ends before t +/- dt.
      double t_from = t, t_to = t;
      if (heading != HeadingMode::kFdForward && defined(t - dt_s)) t_from = t - dt_s;
      if (heading != HeadingMode::kFdBackward && defined(t + dt_s)) t_to = t + dt_s;
      if (t_from == t && t_to == t) {
        if (defined(t + dt_s)) t_to = t + dt_s; else t_from = t - dt_s;
      }
      const Pose<double> a = trajectory.At(t_from).pose;
      const Pose<double> b = trajectory.At(t_to).pose;
      r.pose.theta = std::atan2(b.y - a.y, b.x - a.x);
    }
    samples.push_back(r);
  }
  return samples;
}

}  // namespace kinetune::models
