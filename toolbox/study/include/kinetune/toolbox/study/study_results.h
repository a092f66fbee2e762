#pragma once
// The results file of a study: JSON Lines, a header line naming the study (and its
// fingerprint), then one line per finished run. A run's line is appended with one write and
// flushed to disk before the run counts as done, so killing the process at any moment loses at
// most the runs in flight; a torn last line (from a kill mid-write) is dropped on reopening.

#include <set>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

namespace kinetune::toolbox {

class StudyResultsFile {
 public:
  /// Opens `path` for the study with `fingerprint`: creates it (with its header) when absent;
  /// when present, loads the finished runs and checks the header. A file of another study,
  /// or of an edited one, is refused (ConfigError) unless `force`, which starts it anew
  /// (the old file is kept as path + ".old").
  StudyResultsFile(std::string path, const std::string& study_name,
                   const std::string& fingerprint, bool force);

  /// Keys of the runs already in the file.
  const std::set<std::string>& finished() const { return finished_; }

  /// Appends one run's record (must hold "key"). Thread-safe. Throws std::runtime_error when
  /// the disk refuses the write; the file then still ends with a complete line.
  void Append(const nlohmann::json& record);

  /// Every run record of a results file (the header excluded); a torn last line is skipped.
  /// Throws ConfigError when the file is missing or is not a kinetune results file.
  static std::vector<nlohmann::json> ReadRecords(const std::string& path,
                                                 nlohmann::json* header = nullptr);

 private:
  std::string path_;
  std::set<std::string> finished_;
};

}  // namespace kinetune::toolbox
