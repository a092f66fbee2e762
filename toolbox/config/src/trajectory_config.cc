#include "kinetune/toolbox/config/trajectory_config.h"

#include <cmath>
#include <filesystem>
#include <limits>

#include "kinetune/toolbox/io/config_error.h"

namespace kinetune::toolbox {

namespace {

template <typename Params>
void Validate(const Params& params, const std::string& source) {
  std::string error;
  if (!params.IsValid(&error)) throw ConfigError(source + ": " + error);
}

void ReadCircle(JsonReader& in, models::CircleParams& p) {
  p.radius_m = in.Number("radius_m", p.radius_m);
  p.angular_rate_radps = in.Number("angular_rate_radps", p.angular_rate_radps);
  p.center_x_m = in.Number("center_x_m", p.center_x_m);
  p.center_y_m = in.Number("center_y_m", p.center_y_m);
}

void ReadLemniscate(JsonReader& in, models::LemniscateParams& p) {
  p.center_x_m = in.Number("center_x_m", p.center_x_m);
  p.center_y_m = in.Number("center_y_m", p.center_y_m);
  p.amplitude_x_m = in.Number("amplitude_x_m", p.amplitude_x_m);
  p.amplitude_y_m = in.Number("amplitude_y_m", p.amplitude_y_m);
  p.period_s = in.Number("period_s", p.period_s);
}

// JSON has no infinity: an open window is written without "end_s".
std::vector<models::SineTerm> ReadTerms(JsonReader& in, const std::string& key,
                                        const std::string& source) {
  std::vector<models::SineTerm> terms;
  if (!in.Has(key)) return terms;
  const nlohmann::json& list = in.Raw(key, "a list of {amplitude, period_s, phase_rad, "
                                           "start_s, end_s} objects");
  if (!list.is_array()) in.Fail(key, "a list of {amplitude, period_s, phase_rad, start_s, end_s}");
  for (std::size_t i = 0; i < list.size(); ++i) {
    JsonReader term(list[i], source, "trajectory." + key + "[" + std::to_string(i) + "]");
    models::SineTerm s;
    s.amplitude = term.Number("amplitude");
    s.period_s = term.Number("period_s");
    s.phase_rad = term.Number("phase_rad", s.phase_rad);
    s.start_s = term.Number("start_s", s.start_s);
    s.end_s = term.Number("end_s", s.end_s);
    term.RejectUnknownKeys();
    terms.push_back(s);
  }
  return terms;
}

void ReadTwistProfile(JsonReader& in, models::TwistProfileParams& p, const std::string& source) {
  JsonReader start = in.Object("start");
  p.start.x = start.Number("x_m", p.start.x);
  p.start.y = start.Number("y_m", p.start.y);
  p.start.theta = start.Number("theta_rad", p.start.theta);
  start.RejectUnknownKeys();
  p.duration_s = in.Number("duration_s", p.duration_s);
  p.speed_mps = in.Number("speed_mps", p.speed_mps);
  p.speed_terms = ReadTerms(in, "speed_terms", source);
  p.turn_rate_radps = in.Number("turn_rate_radps", p.turn_rate_radps);
  p.turn_rate_terms = ReadTerms(in, "turn_rate_terms", source);
}

nlohmann::json TermsToJson(const std::vector<models::SineTerm>& terms) {
  nlohmann::json list = nlohmann::json::array();
  for (const models::SineTerm& s : terms) {
    nlohmann::json t = {{"amplitude", s.amplitude}, {"period_s", s.period_s},
                        {"phase_rad", s.phase_rad}, {"start_s", s.start_s}};
    if (std::isfinite(s.end_s)) t["end_s"] = s.end_s;
    list.push_back(t);
  }
  return list;
}

}  // namespace

void ReadTrajectoryConfig(JsonReader in, TrajectoryConfig& t, const std::string& source,
                          const std::string& base_dir) {
  const std::string type = in.String("type", t.type);
  if (type != t.type) {  // a new type starts from its defaults
    t = TrajectoryConfig{};
    t.type = type;
  }
  if (type == "circle") {
    ReadCircle(in, t.circle);
    Validate(t.circle, source);
  } else if (type == "lemniscate") {
    ReadLemniscate(in, t.lemniscate);
    Validate(t.lemniscate, source);
  } else if (type == "twist_profile") {
    ReadTwistProfile(in, t.twist_profile, source);
    Validate(t.twist_profile, source);
  } else if (type == "csv") {
    std::filesystem::path file = in.String("file", t.csv_file.empty() ? std::nullopt
                                                      : std::optional<std::string>(t.csv_file));
    if (file.is_relative()) file = std::filesystem::path(base_dir) / file;
    std::error_code error;  // a name the system refuses (e.g. too long) is no CSV file either
    if (!std::filesystem::is_regular_file(file, error)) {
      throw ConfigError(in.Field("file") + " = \"" + file.string() +
                        "\"; must name an existing CSV file with rows t,x,y,theta");
    }
    t.csv_file = file.lexically_normal().string();
  } else {
    in.Fail("type", "one of: circle, lemniscate, twist_profile, csv");
  }
  in.RejectUnknownKeys();
}

nlohmann::json TrajectoryConfig::ToJson() const {
  nlohmann::json t = {{"type", type}};
  if (type == "circle") {
    const auto& p = circle;
    t.update({{"radius_m", p.radius_m}, {"angular_rate_radps", p.angular_rate_radps},
              {"center_x_m", p.center_x_m}, {"center_y_m", p.center_y_m}});
  } else if (type == "lemniscate") {
    const auto& p = lemniscate;
    t.update({{"center_x_m", p.center_x_m}, {"center_y_m", p.center_y_m},
              {"amplitude_x_m", p.amplitude_x_m}, {"amplitude_y_m", p.amplitude_y_m},
              {"period_s", p.period_s}});
  } else if (type == "twist_profile") {
    const auto& p = twist_profile;
    t.update({{"start", {{"x_m", p.start.x}, {"y_m", p.start.y}, {"theta_rad", p.start.theta}}},
              {"duration_s", p.duration_s},
              {"speed_mps", p.speed_mps},
              {"speed_terms", TermsToJson(p.speed_terms)},
              {"turn_rate_radps", p.turn_rate_radps},
              {"turn_rate_terms", TermsToJson(p.turn_rate_terms)}});
  } else {
    t["file"] = csv_file;
  }
  return t;
}

}  // namespace kinetune::toolbox
