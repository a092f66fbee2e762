// Replays every input of the fuzz targets' committed seed corpus (tests/fuzz/corpus/<target>/)
// and every input that once broke a target (regressions/<target>/) through the same checks
// the fuzzers run, so that a fixed crash stays fixed in the ordinary (non-clang) test suite.

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <functional>
#include <sstream>
#include <string>
#include <vector>

#include "../fuzz/case_config_check.h"
#include "../fuzz/csv_trajectory_check.h"
#include "../fuzz/design_config_check.h"
#include "../fuzz/study_config_check.h"
#include "../fuzz/weights_check.h"

namespace {

namespace fs = std::filesystem;
using Check = std::function<void(const std::uint8_t*, std::size_t)>;

struct Target {
  std::string name;
  Check check;
};

const std::vector<Target>& Targets() {
  static const std::vector<Target> targets = {
      {"case_config", kinetune::fuzz::CheckCaseConfigInput},
      {"design_config", kinetune::fuzz::CheckDesignConfigInput},
      {"study_config", kinetune::fuzz::CheckStudyConfigInput},
      {"weights", kinetune::fuzz::CheckWeightsInput},
      {"csv_trajectory", kinetune::fuzz::CheckCsvTrajectoryInput},
  };
  return targets;
}

// Runs `check` on every file of `folder`, each read whole; returns how many were replayed (the
// check ran on the file's bytes, whether it passed or reported a broken promise).
int ReplayFolder(const fs::path& folder, const Check& check) {
  int count = 0;
  if (!fs::is_directory(folder)) return 0;
  for (const auto& entry : fs::directory_iterator(folder)) {
    if (!entry.is_regular_file() || entry.path().filename() == "README.md") continue;
    std::ifstream in(entry.path(), std::ios::binary);
    std::ostringstream bytes;
    bytes << in.rdbuf();
    const std::string input = bytes.str();
    if (input.size() != entry.file_size()) {
      ADD_FAILURE() << entry.path() << ": read " << input.size() << " of " << entry.file_size()
                    << " bytes";
      continue;
    }
    try {
      check(reinterpret_cast<const std::uint8_t*>(input.data()), input.size());
    } catch (const kinetune::fuzz::ContractViolation& e) {
      ADD_FAILURE() << entry.path() << ": " << e.what();
    }
    ++count;
  }
  return count;
}

// Every file under `root` but README.md, at any depth.
int CountInputs(const fs::path& root) {
  int count = 0;
  for (const auto& entry : fs::recursive_directory_iterator(root)) {
    if (entry.is_regular_file() && entry.path().filename() != "README.md") ++count;
  }
  return count;
}

TEST(FuzzReplay, SeedCorpusKeepsEveryPromise) {
  for (const auto& target : Targets()) {
    SCOPED_TRACE(target.name);
    EXPECT_GT(ReplayFolder(fs::path(KINETUNE_FUZZ_CORPUS_DIR) / target.name, target.check), 0)
        << "no seed inputs for " << target.name;
  }
}

TEST(FuzzReplay, InputsThatOnceCrashedAreHandled) {
  const fs::path root = fs::path(KINETUNE_FAULTS_DIR) / "regressions";
  ASSERT_TRUE(fs::is_directory(root)) << root;
  int total = 0;
  for (const auto& target : Targets()) {
    SCOPED_TRACE(target.name);
    total += ReplayFolder(root / target.name, target.check);
  }
  RecordProperty("inputs", total);
  // A replay that finds nothing (a moved folder, a renamed target) must not pass as a replay.
  EXPECT_GT(total, 0) << "no regression inputs under " << root;
  // Every committed input was replayed: none sits in a folder no target reads.
  EXPECT_EQ(total, CountInputs(root))
      << "inputs under " << root << " outside the folders of " << Targets().size() << " targets";
}

}  // namespace
