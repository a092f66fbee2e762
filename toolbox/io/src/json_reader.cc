#include "kinetune/toolbox/io/json_reader.h"

#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>

namespace kinetune::toolbox {

namespace {
const nlohmann::json& EmptyObject() {
  static const nlohmann::json empty = nlohmann::json::object();
  return empty;
}
}  // namespace

JsonReader::JsonReader(const nlohmann::json& object, std::string source, std::string path)
    : object_(object), source_(std::move(source)), path_(std::move(path)) {
  if (!object_.is_object()) {
    throw ConfigError(source_ + ": " + (path_.empty() ? "the document" : path_) + " is " +
                      std::string(object_.type_name()) + "; must be an object {...}");
  }
}

std::string JsonReader::Dotted(const std::string& key) const {
  return path_.empty() ? key : path_ + "." + key;
}

std::string JsonReader::Field(const std::string& key) const {
  return source_ + ": " + Dotted(key);
}

void JsonReader::Fail(const std::string& key, const std::string& rule) const {
  std::string shown = "(missing)";
  if (auto it = object_.find(key); it != object_.end()) shown = it->dump();
  throw ConfigError(Field(key) + " = " + shown + "; must be " + rule);
}

bool JsonReader::Has(const std::string& key) const { return object_.contains(key); }

const nlohmann::json* JsonReader::Find(const std::string& key) {
  read_.insert(key);
  auto it = object_.find(key);
  return it == object_.end() ? nullptr : &*it;
}

double JsonReader::Number(const std::string& key, std::optional<double> fallback) {
  const nlohmann::json* value = Find(key);
  if (value == nullptr) {
    if (fallback) return *fallback;
    Fail(key, "a number (required)");
  }
  if (!value->is_number()) Fail(key, "a number");
  return value->get<double>();
}

int JsonReader::Integer(const std::string& key, std::optional<int> fallback) {
  const nlohmann::json* value = Find(key);
  if (value == nullptr) {
    if (fallback) return *fallback;
    Fail(key, "an integer (required)");
  }
  if (value->is_number_integer()) {
    const auto v = value->get<std::int64_t>();
    if (v >= std::numeric_limits<int>::min() && v <= std::numeric_limits<int>::max()) {
      return static_cast<int>(v);
    }
  }
  Fail(key, "an integer");
}

bool JsonReader::Boolean(const std::string& key, std::optional<bool> fallback) {
  const nlohmann::json* value = Find(key);
  if (value == nullptr) {
    if (fallback) return *fallback;
    Fail(key, "true or false (required)");
  }
  if (!value->is_boolean()) Fail(key, "true or false");
  return value->get<bool>();
}

std::string JsonReader::String(const std::string& key, std::optional<std::string> fallback) {
  const nlohmann::json* value = Find(key);
  if (value == nullptr) {
    if (fallback) return *fallback;
    Fail(key, "a string (required)");
  }
  if (!value->is_string()) Fail(key, "a string");
  return value->get<std::string>();
}

std::vector<std::string> JsonReader::StringList(const std::string& key,
                                                std::optional<std::vector<std::string>> fallback) {
  const nlohmann::json* value = Find(key);
  if (value == nullptr) {
    if (fallback) return *fallback;
    Fail(key, "a list of strings (required)");
  }
  if (!value->is_array()) Fail(key, "a list of strings");
  std::vector<std::string> list;
  for (const auto& item : *value) {
    if (!item.is_string()) Fail(key, "a list of strings");
    list.push_back(item.get<std::string>());
  }
  return list;
}

const nlohmann::json& JsonReader::Raw(const std::string& key, const std::string& rule) {
  const nlohmann::json* value = Find(key);
  if (value == nullptr) Fail(key, rule + " (required)");
  return *value;
}

JsonReader JsonReader::Object(const std::string& key, bool required) {
  const nlohmann::json* value = Find(key);
  if (value == nullptr) {
    if (required) Fail(key, "an object {...} (required)");
    return JsonReader(EmptyObject(), source_, Dotted(key));
  }
  if (!value->is_object()) Fail(key, "an object {...}");
  return JsonReader(*value, source_, Dotted(key));
}

void JsonReader::RejectUnknownKeys() const {
  for (const auto& [key, value] : object_.items()) {
    if (read_.count(key) != 0) continue;
    std::string allowed;
    for (const auto& k : read_) allowed += (allowed.empty() ? "" : ", ") + k;
    throw ConfigError(Field(key) + " is not a known field; allowed here: " + allowed);
  }
}

std::optional<nlohmann::json> ReadJsonFile(const std::string& path) {
  std::ifstream in(path);
  if (!in) return std::nullopt;
  try {
    return nlohmann::json::parse(in);
  } catch (const nlohmann::json::exception& e) {  // also out_of_range: "1e400"
    throw ConfigError(path + ": not valid JSON: " + e.what());
  }
}

std::string BaseDirOf(const std::string& path) {
  const std::filesystem::path dir = std::filesystem::path(path).parent_path();
  return dir.empty() ? "." : dir.string();
}

}  // namespace kinetune::toolbox
