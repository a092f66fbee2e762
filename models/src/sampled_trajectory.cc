#include "kinetune/models/sampled_trajectory.h"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <fstream>
#include <numbers>
#include <sstream>
#include <stdexcept>

namespace kinetune::models {

namespace {

// Headings are unwrapped so that interpolating between 3.1 and -3.1 turns 0.08 rad, not 6.2.
void UnwrapHeadings(std::vector<TimedPose>& samples) {
  constexpr double kTwoPi = 2 * std::numbers::pi;
  for (std::size_t i = 1; i < samples.size(); ++i) {
    const double jump = samples[i].pose.theta - samples[i - 1].pose.theta;
    samples[i].pose.theta -= kTwoPi * std::round(jump / kTwoPi);
  }
}

std::string SampleName(const std::string& trajectory, std::size_t index) {
  return "trajectory '" + trajectory + "' sample " + std::to_string(index);
}

}  // namespace

SampledTrajectory::SampledTrajectory(std::string name, std::vector<TimedPose> samples)
    : name_(std::move(name)), samples_(std::move(samples)) {
  if (samples_.size() < 2) {
    throw std::invalid_argument("trajectory '" + name_ + "' has " +
                                std::to_string(samples_.size()) +
                                " samples; must have at least 2");
  }
  for (std::size_t i = 0; i < samples_.size(); ++i) {
    const TimedPose& s = samples_[i];
    if (!std::isfinite(s.t_s) || !std::isfinite(s.pose.x) || !std::isfinite(s.pose.y) ||
        !std::isfinite(s.pose.theta)) {
      throw std::invalid_argument(SampleName(name_, i) + " has a non-finite value; t, x, y and " +
                                  "theta must be finite numbers");
    }
    if (i > 0 && !(s.t_s > samples_[i - 1].t_s)) {
      std::ostringstream os;
      os << SampleName(name_, i) << ": t = " << s.t_s << " after t = " << samples_[i - 1].t_s
         << "; times must be strictly increasing";
      throw std::invalid_argument(os.str());
    }
    // Finite samples 2e308 apart would interpolate to infinities and NaN (0 * inf) at the
    // samples themselves, and the heading unwrapping would overflow.
    if (i > 0) {
      const TimedPose& p = samples_[i - 1];
      if (!std::isfinite(s.t_s - p.t_s) || !std::isfinite(s.pose.x - p.pose.x) ||
          !std::isfinite(s.pose.y - p.pose.y) || !std::isfinite(s.pose.theta - p.pose.theta)) {
        throw std::invalid_argument(SampleName(name_, i) + ": its difference to sample " +
                                    std::to_string(i - 1) + " overflows a double; t, x, y " +
                                    "and theta must be of moderate size");
      }
    }
  }
  UnwrapHeadings(samples_);
}

SampledTrajectory SampledTrajectory::FromCsvFile(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw std::invalid_argument("trajectory file '" + path + "' cannot be opened");
  static constexpr const char* kColumns[] = {"t", "x", "y", "theta"};
  std::vector<TimedPose> samples;
  std::string line;
  int line_number = 0;
  bool header_allowed = true;  // the first non-comment line may name the columns
  while (std::getline(in, line)) {
    ++line_number;
    if (!line.empty() && line.back() == '\r') line.pop_back();
    const auto first = line.find_first_not_of(" \t");
    if (first == std::string::npos || line[first] == '#') continue;
    std::replace(line.begin(), line.end(), ',', ' ');
    std::istringstream fields(line);
    std::vector<std::string> tokens;
    for (std::string token; fields >> token;) tokens.push_back(token);
    const std::string where = path + ":" + std::to_string(line_number) + ": ";
    if (header_allowed && !tokens.empty() && tokens[0] == "t") {
      header_allowed = false;
      continue;
    }
    header_allowed = false;
    if (tokens.size() != 4) {
      throw std::invalid_argument(where + "expected four numbers 't,x,y,theta', found " +
                                  std::to_string(tokens.size()) + " fields");
    }
    double values[4];
    for (int i = 0; i < 4; ++i) {
      const std::string& token = tokens[i];
      const char* begin = token.data() + (token[0] == '+' ? 1 : 0);
      const auto [end_ptr, ec] = std::from_chars(begin, token.data() + token.size(), values[i]);
      if (ec != std::errc() || end_ptr != token.data() + token.size() ||
          !std::isfinite(values[i])) {
        throw std::invalid_argument(where + kColumns[i] + " = \"" + token +
                                    "\"; must be a finite number");
      }
    }
    samples.push_back({values[0], {values[1], values[2], values[3]}});
  }
  return SampledTrajectory(path, std::move(samples));
}

ReferenceSample SampledTrajectory::At(double t_s) const {
  if (!(t_s >= StartTime() && t_s <= EndTime())) {
    std::ostringstream os;
    os << "trajectory '" << name_ << "' is defined on [" << StartTime() << ", " << EndTime()
       << "] s; asked for t = " << t_s;
    throw std::out_of_range(os.str());
  }
  // Interval [i, i + 1] that holds t_s (the last one for t_s == EndTime()).
  auto upper = std::upper_bound(samples_.begin(), samples_.end(), t_s,
                                [](double t, const TimedPose& s) { return t < s.t_s; });
  const std::size_t i =
      std::min<std::size_t>(std::max<std::ptrdiff_t>(upper - samples_.begin(), 1) - 1,
                            samples_.size() - 2);
  const TimedPose& a = samples_[i];
  const TimedPose& b = samples_[i + 1];
  const double span = b.t_s - a.t_s;
  const double s = (t_s - a.t_s) / span;
  ReferenceSample r;
  r.pose = {a.pose.x + s * (b.pose.x - a.pose.x), a.pose.y + s * (b.pose.y - a.pose.y),
            a.pose.theta + s * (b.pose.theta - a.pose.theta)};
  const double dx = b.pose.x - a.pose.x;
  const double dy = b.pose.y - a.pose.y;
  // Forward speed: the chord's length, negative when the path runs against the heading.
  const double along = dx * std::cos(r.pose.theta) + dy * std::sin(r.pose.theta);
  r.twist = {std::copysign(std::hypot(dx, dy), along) / span,
             (b.pose.theta - a.pose.theta) / span};
  return r;
}

std::string SampleAsCsv(const Trajectory& path, double duration_s, double step_s) {
  if (!(step_s > 0) || !(duration_s >= 0)) {
    throw std::invalid_argument("SampleAsCsv: needs step_s > 0 and duration_s >= 0");
  }
  std::ostringstream csv;
  csv.precision(17);
  csv << "t,x,y,theta\n";
  const auto row = [&](double t) {
    const ReferenceSample r = path.At(t);
    csv << t << "," << r.pose.x << "," << r.pose.y << "," << r.pose.theta << "\n";
  };
  int i = 0;
  for (; i * step_s < duration_s; ++i) row(i * step_s);
  row(duration_s);
  return csv.str();
}

}  // namespace kinetune::models
