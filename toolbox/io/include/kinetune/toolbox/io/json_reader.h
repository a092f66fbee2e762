#pragma once
// Strict reading of a JSON object: every key must be known, every value of the right type,
// and every error names the full field path ("paper.json: controller.hidden_size = ...").

#include <functional>
#include <optional>
#include <set>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "kinetune/toolbox/io/config_error.h"

namespace kinetune::toolbox {

class JsonReader {
 public:
  /// `source` names the file (or preset) in messages; `path` is the field path of `object`
  /// ("" at the root). Throws ConfigError when `object` is not a JSON object.
  JsonReader(const nlohmann::json& object, std::string source, std::string path = "");

  bool Has(const std::string& key) const;
  double Number(const std::string& key, std::optional<double> fallback = std::nullopt);
  int Integer(const std::string& key, std::optional<int> fallback = std::nullopt);
  bool Boolean(const std::string& key, std::optional<bool> fallback = std::nullopt);
  std::string String(const std::string& key, std::optional<std::string> fallback = std::nullopt);
  std::vector<std::string> StringList(const std::string& key,
                                      std::optional<std::vector<std::string>> fallback = {});
  /// The value at `key` as it is (marked as read); ConfigError when absent.
  const nlohmann::json& Raw(const std::string& key, const std::string& rule);
  /// The nested object at `key`; an empty one when absent and `required` is false.
  JsonReader Object(const std::string& key, bool required = false);

  /// Full name of a field for messages: "source: path.key".
  std::string Field(const std::string& key) const;
  /// Throws ConfigError "<source>: <path.key> = <value>; must be <rule>".
  [[noreturn]] void Fail(const std::string& key, const std::string& rule) const;
  /// Throws ConfigError if any key was never read, listing the keys that are allowed.
  void RejectUnknownKeys() const;

 private:
  const nlohmann::json* Find(const std::string& key);
  std::string Dotted(const std::string& key) const;

  const nlohmann::json& object_;
  std::string source_;
  std::string path_;
  std::set<std::string> read_;
};

/// The JSON document in the file at `path`, for the config loaders: nullopt when the file
/// cannot be opened (the caller says what else the name could have been); ConfigError
/// "<path>: not valid JSON: ..." when it is not JSON, a number out of a double's range
/// included.
std::optional<nlohmann::json> ReadJsonFile(const std::string& path);

/// The folder against which paths written inside the file at `path` are resolved.
std::string BaseDirOf(const std::string& path);

}  // namespace kinetune::toolbox
