#include "kinetune/toolbox/study/study_results.h"

#include <fcntl.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <mutex>
#include <sstream>
#include <stdexcept>

#include "kinetune/toolbox/io/atomic_file.h"
#include "kinetune/toolbox/io/config_error.h"
#include "kinetune/toolbox/io/version.h"
#include "kinetune/toolbox/study/machine.h"

namespace kinetune::toolbox {

namespace {

constexpr const char* kFormat = "kinetune-study-results-1";

std::mutex& AppendMutex() {
  static std::mutex mutex;
  return mutex;
}

// Complete lines of the file, and the byte length they cover (a torn tail is excluded).
std::vector<std::string> CompleteLines(const std::string& path, std::size_t* length) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream buffer;
  buffer << in.rdbuf();
  const std::string text = buffer.str();
  std::vector<std::string> lines;
  std::size_t start = 0;
  for (std::size_t i = 0; i < text.size(); ++i) {
    if (text[i] == '\n') {
      lines.push_back(text.substr(start, i - start));
      start = i + 1;
    }
  }
  *length = start;
  return lines;
}

void WriteAll(const std::string& path, const std::string& text) {
  const int fd = ::open(path.c_str(), O_WRONLY | O_APPEND | O_CREAT | O_CLOEXEC, 0644);
  if (fd < 0) {
    throw std::runtime_error("cannot open results file '" + path + "': " + std::strerror(errno));
  }
  // A write that fails part-way (disk full, file size limit) would leave a torn record that
  // the next append glues to its own: cut the file back to where this record started.
  const off_t start = ::lseek(fd, 0, SEEK_END);
  const char* data = text.data();
  std::size_t left = text.size();
  while (left > 0) {
    const ssize_t n = ::write(fd, data, left);
    if (n < 0 && errno == EINTR) continue;
    if (n < 0) {
      const int saved = errno;
      if (start >= 0) {
        // Should even this fail, a resume still drops a torn last line.
        [[maybe_unused]] const int cut = ::ftruncate(fd, start);
      }
      ::close(fd);
      throw std::runtime_error("cannot append to '" + path + "': " + std::strerror(saved));
    }
    data += n;
    left -= static_cast<std::size_t>(n);
  }
  ::fsync(fd);
  ::close(fd);
}

}  // namespace

StudyResultsFile::StudyResultsFile(std::string path, const std::string& study_name,
                                   const std::string& fingerprint, bool force)
    : path_(std::move(path)) {
  nlohmann::json header = {{"format", kFormat},
                           {"study", study_name},
                           {"fingerprint", fingerprint},
                           {"kinetune_version", kinetune::kVersion},
                           {"machine", MachineDescription()}};
  std::error_code exists_error;
  if (std::filesystem::exists(path_, exists_error)) {
    nlohmann::json existing;
    std::vector<nlohmann::json> records;
    try {
      records = ReadRecords(path_, &existing);
    } catch (const ConfigError&) {
      if (!force) throw;
    }
    const bool same = existing.value("fingerprint", "") == fingerprint;
    if (!same && !force) {
      throw ConfigError("results file '" + path_ + "' belongs to study '" +
                        existing.value("study", "?") + "' (fingerprint " +
                        existing.value("fingerprint", "?") + "), not to this study ('" +
                        study_name + "', " + fingerprint +
                        "); the study file changed or the path is wrong. Use --force to start "
                        "the results anew (the old file is kept as .old)");
    }
    if (same) {
      // Drop a torn last line, so that appends start on a line of their own.
      std::size_t complete = 0;
      CompleteLines(path_, &complete);
      if (complete != std::filesystem::file_size(path_)) {
        std::filesystem::resize_file(path_, complete);
      }
      for (const auto& r : records) finished_.insert(r.at("key").get<std::string>());
      return;
    }
    std::filesystem::rename(path_, path_ + ".old");
  }
  WriteFileAtomically(path_, header.dump() + "\n");
}

void StudyResultsFile::Append(const nlohmann::json& record) {
  const std::string line = record.dump() + "\n";
  std::lock_guard<std::mutex> lock(AppendMutex());
  WriteAll(path_, line);
  finished_.insert(record.at("key").get<std::string>());
}

std::vector<nlohmann::json> StudyResultsFile::ReadRecords(const std::string& path,
                                                          nlohmann::json* header) {
  std::error_code ec;  // not the throwing overload: a name too long is bad input, not a crash
  if (!std::filesystem::is_regular_file(path, ec)) {
    throw ConfigError("results file '" + path + "' does not exist" +
                      (ec && ec != std::errc::no_such_file_or_directory ? ": " + ec.message()
                                                                         : std::string()));
  }
  std::size_t complete = 0;
  const std::vector<std::string> lines = CompleteLines(path, &complete);
  auto parse = [&](const std::string& line, std::size_t number) {
    try {
      return nlohmann::json::parse(line);
    } catch (const nlohmann::json::exception&) {  // also out_of_range: "1e400"
      throw ConfigError(path + ":" + std::to_string(number) +
                        ": not a JSON line; the file is not a kinetune results file");
    }
  };
  if (lines.empty()) throw ConfigError(path + ": empty; not a kinetune results file");
  const nlohmann::json first = parse(lines[0], 1);
  if (!first.is_object() || first.value("format", "") != kFormat) {
    throw ConfigError(path + ":1: not a kinetune results header");
  }
  if (header != nullptr) *header = first;
  std::vector<nlohmann::json> records;
  for (std::size_t i = 1; i < lines.size(); ++i) {
    nlohmann::json r = parse(lines[i], i + 1);
    if (!r.is_object() || !r.contains("key") || !r["key"].is_string()) {
      throw ConfigError(path + ":" + std::to_string(i + 1) + ": a run record needs a \"key\"");
    }
    records.push_back(std::move(r));
  }
  return records;
}

}  // namespace kinetune::toolbox
