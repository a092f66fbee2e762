#include "kinetune/toolbox/config/suite_config.h"

#include <algorithm>
#include <cmath>
#include <numbers>

#include "kinetune/models/lemniscate_trajectory.h"
#include "kinetune/solvers/random.h"
#include "kinetune/toolbox/config/case_builder.h"
#include "kinetune/toolbox/io/json_reader.h"

namespace kinetune::toolbox {

namespace {

using solvers::Rng;
using solvers::Uniform;
constexpr double kPi = std::numbers::pi;

std::string JoinNames(const std::vector<std::string>& names) {
  std::string joined;
  for (const auto& n : names) joined += (joined.empty() ? "" : ", ") + n;
  return joined;
}

SuiteRange ReadRange(JsonReader& in, const std::string& key, SuiteRange fallback,
                     double lowest, const std::string& unit) {
  if (!in.Has(key)) return fallback;
  const nlohmann::json& v = in.Raw(key, "");
  const std::string rule = "a pair [lo, hi] of finite numbers with " + std::to_string(lowest) +
                           " < lo <= hi (" + unit + ")";
  if (!v.is_array() || v.size() != 2 || !v[0].is_number() || !v[1].is_number()) in.Fail(key, rule);
  SuiteRange r{v[0].get<double>(), v[1].get<double>()};
  if (!std::isfinite(r.lo) || !std::isfinite(r.hi) || !(r.lo > lowest) || !(r.lo <= r.hi)) {
    in.Fail(key, rule);
  }
  return r;
}

// "seed": a whole number a double holds exactly (JSON numbers are doubles).
std::uint64_t ReadSeed(JsonReader& in) {
  const double seed = in.Number("seed", 1.0);
  if (!(seed >= 0) || seed > 0x1p53 || std::floor(seed) != seed) {
    in.Fail("seed", "a whole number in [0, 2^53]");
  }
  return static_cast<std::uint64_t>(seed);
}

double LogUniform(Rng& rng, double lo, double hi) {
  return std::exp(Uniform(rng, std::log(lo), std::log(hi)));
}
double RandomSign(Rng& rng) { return solvers::Uniform01(rng) < 0.5 ? -1.0 : 1.0; }

// The largest |w| a path at speed v may have: the turn-rate and the curvature bounds.
double TurnBound(const SuiteConfig& s, double v) {
  return std::min(s.max_turn_rate_radps, s.max_curvature_1pm * v);
}

TrajectoryConfig TwistPath(double duration_s, double speed,
                           std::vector<models::SineTerm> speed_terms, double turn_rate,
                           std::vector<models::SineTerm> turn_terms) {
  TrajectoryConfig t;
  t.type = "twist_profile";
  t.twist_profile.duration_s = duration_s;
  t.twist_profile.speed_mps = speed;
  t.twist_profile.speed_terms = std::move(speed_terms);
  t.twist_profile.turn_rate_radps = turn_rate;
  t.twist_profile.turn_rate_terms = std::move(turn_terms);
  return t;
}

// A circle of radius v / |w|, either way round.
TrajectoryConfig Circle(const SuiteConfig& s, Rng& rng) {
  const double v = Uniform(rng, s.speed_mps.lo, s.speed_mps.hi);
  // Radii from 0.3 m (or the bounds' tightest) to 5 m, log-uniform: tight and wide alike.
  const double w_max = TurnBound(s, v);
  const double w_min = std::min(w_max, v / 5.0);
  const double w = LogUniform(rng, w_min, std::min(w_max, std::max(w_min, v / 0.3)));
  TrajectoryConfig t;
  t.type = "circle";
  t.circle.radius_m = v / w;
  t.circle.angular_rate_radps = RandomSign(rng) * w;
  return t;
}

// A lemniscate x = ax sin(W t), y = ay sin(2 W t) of aspect ay / ax, its crossing speed
// and period drawn, then scaled to the bounds: its largest curvature (near the tips) does not
// change with W and shrinks as 1 / size; its largest turn rate scales with W.
TrajectoryConfig FigureEight(const SuiteConfig& s, Rng& rng) {
  const double aspect = LogUniform(rng, 0.5, 2.0);
  const double v = Uniform(rng, std::max(s.speed_mps.lo, 0.4 * s.speed_mps.hi), s.speed_mps.hi);
  double w = 2 * kPi / Uniform(rng, 40.0, 100.0);
  double ax = v / (w * std::sqrt(1 + 4 * aspect * aspect));
  // Measured over one period rather than at the tips alone: for some aspects the sharpest
  // turn lies off the tips.
  const auto measure = [&](double& max_rate, double& max_curvature) {
    const models::LemniscateTrajectory path(
        {.amplitude_x_m = ax, .amplitude_y_m = aspect * ax, .period_s = 2 * kPi / w});
    max_rate = max_curvature = 0.0;
    for (int i = 0; i < 2000; ++i) {
      const models::ReferenceSample r = path.At(i * (2 * kPi / w) / 2000);
      max_rate = std::max(max_rate, std::abs(r.twist.omega));
      max_curvature = std::max(max_curvature, std::abs(r.twist.omega) / r.twist.v);
    }
  };
  double max_rate, max_curvature;
  measure(max_rate, max_curvature);
  // A 1% margin covers the turns between the measured instants.
  if (max_curvature > 0.99 * s.max_curvature_1pm) {  // larger, same speed: slower in W
    const double scale = max_curvature / (0.99 * s.max_curvature_1pm);
    ax *= scale;
    w /= scale;
    max_rate /= scale;
  }
  if (max_rate > 0.99 * s.max_turn_rate_radps) w *= 0.99 * s.max_turn_rate_radps / max_rate;
  TrajectoryConfig t;
  t.type = "lemniscate";
  t.lemniscate.center_x_m = 0.0;
  t.lemniscate.amplitude_x_m = ax;
  t.lemniscate.amplitude_y_m = aspect * ax;
  t.lemniscate.period_s = 2 * kPi / w;
  return t;
}

// A sinusoidal weave: w(t) = A sin(2 pi t / P + phase).
TrajectoryConfig Weave(const SuiteConfig& s, Rng& rng, double duration_s) {
  const double v = Uniform(rng, s.speed_mps.lo, s.speed_mps.hi);
  const double amplitude = Uniform(rng, 0.15, 1.0) * TurnBound(s, v);
  const double period = Uniform(rng, 12.0, 60.0);
  const double phase = Uniform(rng, -kPi, kPi);
  return TwistPath(duration_s, v, {}, 0.0,
                   {{RandomSign(rng) * amplitude, period, phase, 0.0, duration_s}});
}

// Straight driving with two to four lane changes: turn-rate pulses of one whole sine period,
// each a shift sideways and back to the original heading.
TrajectoryConfig LaneChange(const SuiteConfig& s, Rng& rng, double duration_s) {
  const double v = Uniform(rng, s.speed_mps.lo, s.speed_mps.hi);
  std::vector<models::SineTerm> pulses;
  const int count = 2 + solvers::UniformIndex(rng, 3);
  double t = Uniform(rng, 2.0, 10.0);
  for (int i = 0; i < count && t < duration_s; ++i) {
    const double period = Uniform(rng, 6.0, 20.0);
    const double amplitude = Uniform(rng, 0.2, 1.0) * TurnBound(s, v);
    pulses.push_back({RandomSign(rng) * amplitude, period, 0.0, t, t + period});
    t += period + Uniform(rng, 3.0, 15.0);
  }
  return TwistPath(duration_s, v, {}, 0.0, std::move(pulses));
}

// A smooth random curve: a varying speed, and a turn rate that is a mean plus three sines of
// random periods, scaled so that it never breaks the bounds at the lowest speed.
TrajectoryConfig Curve(const SuiteConfig& s, Rng& rng, double duration_s) {
  const double v_lo = Uniform(rng, s.speed_mps.lo, s.speed_mps.hi);
  const double v_hi = Uniform(rng, v_lo, s.speed_mps.hi);
  const double mean_v = (v_lo + v_hi) / 2;
  std::vector<models::SineTerm> speed;
  if (v_hi > v_lo) {
    speed.push_back({(v_hi - v_lo) / 2, Uniform(rng, 20.0, 80.0), Uniform(rng, -kPi, kPi), 0.0,
                     duration_s});
  }
  const double bound = Uniform(rng, 0.3, 1.0) * TurnBound(s, v_lo);
  double weights[4];
  double total = 0.0;
  for (double& w : weights) total += (w = Uniform(rng, 0.0, 1.0));
  weights[0] *= 0.5;  // the mean turn rate: a drift, not the main feature
  total -= weights[0];
  std::vector<models::SineTerm> turn;
  for (int i = 1; i < 4; ++i) {
    turn.push_back({RandomSign(rng) * bound * weights[i] / (total + weights[0]),
                    Uniform(rng, 8.0, 60.0), Uniform(rng, -kPi, kPi), 0.0, duration_s});
  }
  return TwistPath(duration_s, mean_v, std::move(speed),
                   RandomSign(rng) * bound * weights[0] / (total + weights[0]), std::move(turn));
}

TrajectoryConfig Straight(const SuiteConfig& s, Rng& rng, double duration_s) {
  return TwistPath(duration_s, Uniform(rng, s.speed_mps.lo, s.speed_mps.hi), {}, 0.0, {});
}

}  // namespace

std::vector<std::string> SuiteFamilies() {
  return {"circle", "figure_eight", "weave", "lane_change", "curve", "straight"};
}

SuiteConfig ParseSuiteConfig(const nlohmann::json& json, const std::string& source,
                             const std::string& path, const std::string& base_dir) {
  JsonReader in(json, source, path);
  SuiteConfig s;
  s.name = in.String("name", s.name);
  if (s.name.empty()) in.Fail("name", "a non-empty string");
  s.seed = ReadSeed(in);
  if (in.Has("counts")) {
    JsonReader counts = in.Object("counts");
    s.counts.clear();
    int total = 0;
    for (const std::string& family : SuiteFamilies()) {
      const int n = counts.Integer(family, 0);
      if (n < 0 || n > 10'000) counts.Fail(family, "an integer between 0 and 10000 (cases)");
      if (n > 0) s.counts[family] = n;
      total += n;
    }
    counts.RejectUnknownKeys();
    if (total == 0) in.Fail("counts", "at least one case, families: " + JoinNames(SuiteFamilies()));
  }
  s.speed_mps = ReadRange(in, "speed_mps", s.speed_mps, 0.0, "m/s");
  s.max_turn_rate_radps = in.Number("max_turn_rate_radps", s.max_turn_rate_radps);
  if (!(s.max_turn_rate_radps > 0) || !std::isfinite(s.max_turn_rate_radps)) {
    in.Fail("max_turn_rate_radps", "a finite number > 0 (rad/s)");
  }
  s.max_curvature_1pm = in.Number("max_curvature_1pm", s.max_curvature_1pm);
  if (!(s.max_curvature_1pm > 0) || !std::isfinite(s.max_curvature_1pm)) {
    in.Fail("max_curvature_1pm", "a finite number > 0 (1/m)");
  }
  s.horizon_s = ReadRange(in, "horizon_s", s.horizon_s, 0.0, "s");
  if (s.horizon_s.hi > 1e5) in.Fail("horizon_s", "at most 1e5 s");
  JsonReader offset = in.Object("offset");
  s.position_offset_m = offset.Number("position_m", s.position_offset_m);
  if (!(s.position_offset_m >= 0) || !std::isfinite(s.position_offset_m)) {
    offset.Fail("position_m", "a finite number >= 0 (m)");
  }
  s.heading_offset_rad = offset.Number("heading_rad", s.heading_offset_rad);
  if (!(s.heading_offset_rad >= 0) || !(s.heading_offset_rad <= kPi)) {
    offset.Fail("heading_rad", "a number in [0, pi] (rad)");
  }
  offset.RejectUnknownKeys();
  if (in.Has("case")) {
    s.base = ResolveCaseValue(in.Raw("case", ""), source, (path.empty() ? "" : path + ".") + "case",
                              base_dir);
  }
  s.case_weights = in.String("case_weights", s.case_weights);
  if (s.case_weights != "uniform" && s.case_weights != "kanayama") {
    in.Fail("case_weights", "\"uniform\" or \"kanayama\"");
  }
  if (in.Has("perturbations")) {
    JsonReader p = in.Object("perturbations");
    s.perturbations.samples = p.Integer("samples");
    if (s.perturbations.samples < 1 || s.perturbations.samples > 1000) {
      p.Fail("samples", "an integer between 1 and 1000 (perturbed copies of every case)");
    }
    s.perturbations.seed = ReadSeed(p);
    s.perturbations.sizes = ReadPerturbationSizes(p);
    p.RejectUnknownKeys();
  }
  in.RejectUnknownKeys();
  return s;
}

nlohmann::json SuitePerturbations::ToJson() const {
  nlohmann::json j = {{"samples", samples}, {"seed", seed}};
  sizes.WriteJson(&j);
  return j;
}

SuiteConfig LoadSuiteConfig(const std::string& path) {
  const std::optional<nlohmann::json> json = ReadJsonFile(path);
  if (!json || !json->is_object()) {
    throw ConfigError("suite \"" + path + "\" is not a readable JSON file with a suite object");
  }
  if (json->contains("suite")) {
    return ParseSuiteConfig(json->at("suite"), path, "suite", BaseDirOf(path));
  }
  return ParseSuiteConfig(*json, path, "", BaseDirOf(path));
}

nlohmann::json SuiteConfig::ToJson() const {
  nlohmann::json counts_json = nlohmann::json::object();
  for (const auto& [family, n] : counts) counts_json[family] = n;
  nlohmann::json j = {{"name", name},
          {"seed", seed},
          {"counts", counts_json},
          {"speed_mps", {speed_mps.lo, speed_mps.hi}},
          {"max_turn_rate_radps", max_turn_rate_radps},
          {"max_curvature_1pm", max_curvature_1pm},
          {"horizon_s", {horizon_s.lo, horizon_s.hi}},
          {"offset", {{"position_m", position_offset_m}, {"heading_rad", heading_offset_rad}}},
          {"case", base.ToJson()}};
  if (case_weights != "uniform") j["case_weights"] = case_weights;
  if (perturbations.Any()) j["perturbations"] = perturbations.ToJson();
  return j;
}

std::string SuiteLabel(const std::string& suite_name, std::size_t cases) {
  return "suite " + suite_name + " (" + std::to_string(cases) + " cases)";
}

std::vector<CaseConfig> GenerateSuite(const SuiteConfig& s) {
  std::vector<CaseConfig> cases;
  const std::vector<std::string> families = SuiteFamilies();
  for (std::uint64_t family_index = 0; family_index < families.size(); ++family_index) {
    const std::string& family = families[family_index];
    const auto it = s.counts.find(family);
    if (it == s.counts.end()) continue;
    for (int i = 0; i < it->second; ++i) {
      // One engine per case, from (seed, family, index): a case does not change when another
      // family's count does.
      Rng rng(solvers::MixSeed(solvers::MixSeed(s.seed) ^
                               solvers::MixSeed((family_index << 32) | static_cast<unsigned>(i))));
      CaseConfig c = s.base;
      c.name = s.name + "-" + family + "-" + std::to_string(i);
      const double horizon_s = Uniform(rng, s.horizon_s.lo, s.horizon_s.hi);
      const double steps = std::round(horizon_s / c.timing.dt_s);
      if (!(steps <= 1e7)) {  // the case config's own bound on a horizon
        throw ConfigError(s.name + ": horizon_s up to " + std::to_string(s.horizon_s.hi) +
                          " s at dt_s = " + std::to_string(c.timing.dt_s) +
                          " s is more than 10^7 steps; must be at most 10^7 steps");
      }
      c.timing.horizon = std::max(1, static_cast<int>(steps));
      // The path covers every sample the loop reads, and a margin for finite-difference
      // headings.
      const double duration_s = (c.timing.horizon + c.timing.reference_lead + 2) * c.timing.dt_s;
      if (family == "circle") c.trajectory = Circle(s, rng);
      else if (family == "figure_eight") c.trajectory = FigureEight(s, rng);
      else if (family == "weave") c.trajectory = Weave(s, rng, duration_s);
      else if (family == "lane_change") c.trajectory = LaneChange(s, rng, duration_s);
      else if (family == "curve") c.trajectory = Curve(s, rng, duration_s);
      else c.trajectory = Straight(s, rng, duration_s);
      // The robot starts off the path's start: anywhere within the position offset, its
      // heading within the heading offset of the path's.
      const models::ReferenceSample start = MakeTrajectory(c.trajectory)->At(0.0);
      const double distance = s.position_offset_m * std::sqrt(solvers::Uniform01(rng));
      const double bearing = Uniform(rng, -kPi, kPi);
      c.initial_pose = {start.pose.x + distance * std::cos(bearing),
                        start.pose.y + distance * std::sin(bearing),
                        start.pose.theta + Uniform(rng, -s.heading_offset_rad,
                                                   s.heading_offset_rad)};
      cases.push_back(std::move(c));
    }
  }
  return cases;
}

}  // namespace kinetune::toolbox
