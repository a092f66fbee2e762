#include "kinetune/toolbox/io/weights_io.h"

#include <algorithm>
#include <cctype>
#include <charconv>
#include <fstream>
#include <sstream>

#include <nlohmann/json.hpp>

#include "kinetune/toolbox/io/config_error.h"

namespace kinetune::toolbox {

namespace {

std::vector<double> FromJsonArray(const nlohmann::json& array, const std::string& source,
                                  const std::string& field) {
  if (!array.is_array()) throw ConfigError(source + ": " + field + " must be an array of numbers");
  std::vector<double> weights;
  weights.reserve(array.size());
  for (std::size_t i = 0; i < array.size(); ++i) {
    if (!array[i].is_number()) {
      throw ConfigError(source + ": " + field + "[" + std::to_string(i) + "] = " +
                        array[i].dump() + "; must be a number");
    }
    weights.push_back(array[i].get<double>());
  }
  return weights;
}

}  // namespace

std::vector<double> ParseWeights(const std::string& text, const std::string& source) {
  const auto first = text.find_first_not_of(" \t\r\n");
  if (first == std::string::npos) throw ConfigError(source + ": holds no weights");
  if (text[first] == '[' || text[first] == '{') {
    nlohmann::json json;
    try {
      json = nlohmann::json::parse(text);
    } catch (const nlohmann::json::exception& e) {  // also out_of_range: "1e400"
      throw ConfigError(source + ": not valid JSON: " + e.what());
    }
    if (json.is_array()) return FromJsonArray(json, source, "weights");
    if (!json.contains("weights")) {
      throw ConfigError(source + ": a JSON object must hold the field \"weights\" (an array)");
    }
    return FromJsonArray(json["weights"], source, "weights");
  }
  std::vector<double> weights;
  const char* p = text.data();
  const char* end = p + text.size();
  while (true) {
    while (p < end && (std::isspace(static_cast<unsigned char>(*p)) || *p == ',')) ++p;
    if (p == end) break;
    double value = 0;
    const char* start = p;
    if (*p == '+') ++p;  // from_chars takes no leading '+'
    auto [next, ec] = std::from_chars(p, end, value);
    if (ec != std::errc() ||
        (next < end && !std::isspace(static_cast<unsigned char>(*next)) && *next != ',')) {
      std::string token(start, std::find_if(start, end, [](char c) {
                          return std::isspace(static_cast<unsigned char>(c)) || c == ',';
                        }));
      throw ConfigError(source + ": entry " + std::to_string(weights.size()) + " is \"" + token +
                        "\"; must be a number");
    }
    weights.push_back(value);
    p = next;
  }
  return weights;
}

std::vector<double> LoadWeightsFile(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw ConfigError("weights file '" + path + "' cannot be opened");
  std::ostringstream text;
  text << in.rdbuf();
  return ParseWeights(text.str(), path);
}

}  // namespace kinetune::toolbox
