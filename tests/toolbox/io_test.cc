#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <filesystem>
#include <fstream>
#include <sstream>

#include <gtest/gtest.h>

#include "common/temp_path.h"

#include "kinetune/toolbox/io/atomic_file.h"
#include "kinetune/toolbox/io/config_error.h"
#include "kinetune/toolbox/design/time_series.h"
#include "kinetune/toolbox/io/weights_io.h"

namespace kinetune::toolbox {
namespace {

std::string ErrorOf(const std::string& text) {
  try {
    ParseWeights(text, "w.txt");
  } catch (const ConfigError& e) {
    return e.what();
  }
  return "(no error)";
}

TEST(Weights, AllFormats) {
  const std::vector<double> expected = {0.5, -1.25, 3e-3, 2.0};
  EXPECT_EQ(ParseWeights("0.5 -1.25\n3e-3\t+2", "w"), expected);
  EXPECT_EQ(ParseWeights("0.5,-1.25, 3e-3,2\n", "w"), expected);
  EXPECT_EQ(ParseWeights("[0.5, -1.25, 0.003, 2]", "w"), expected);
  EXPECT_EQ(ParseWeights("{\"weights\": [0.5, -1.25, 0.003, 2], \"seed\": 3}", "w"), expected);
  EXPECT_TRUE(std::isnan(ParseWeights("nan 1", "w")[0]));
}

TEST(Weights, BadInputNamesTheEntry) {
  EXPECT_EQ(ErrorOf(""), "w.txt: holds no weights");
  EXPECT_EQ(ErrorOf("0.1 0.2 abc 0.4"), "w.txt: entry 2 is \"abc\"; must be a number");
  EXPECT_EQ(ErrorOf("0.1 0.2x"), "w.txt: entry 1 is \"0.2x\"; must be a number");
  EXPECT_EQ(ErrorOf("[0.1, \"a\"]"), "w.txt: weights[1] = \"a\"; must be a number");
  EXPECT_EQ(ErrorOf("{\"w\": []}"),
            "w.txt: a JSON object must hold the field \"weights\" (an array)");
  EXPECT_NE(ErrorOf("[0.1,").find("not valid JSON"), std::string::npos);
  EXPECT_THROW(LoadWeightsFile("/nonexistent/w.txt"), ConfigError);
}

TEST(AtomicFile, WritesAndReplaces) {
  const auto dir = kinetune::test_support::TestTempPath("kinetune-atomic-test");
  std::filesystem::create_directories(dir);
  const std::string path = (dir / "out.csv").string();
  WriteFileAtomically(path, "first\n");
  WriteFileAtomically(path, "second\n");
  std::ifstream in(path);
  std::stringstream text;
  text << in.rdbuf();
  EXPECT_EQ(text.str(), "second\n");
  EXPECT_EQ(std::distance(std::filesystem::directory_iterator(dir),
                          std::filesystem::directory_iterator()),
            1);  // no temporary left behind
  std::filesystem::remove_all(dir);
}

TEST(AtomicFile, UnwritableFolderFailsCleanly) {
  const auto dir = kinetune::test_support::TestTempPath("kinetune-readonly-test");
  std::filesystem::create_directories(dir);
  const std::string path = (dir / "out.csv").string();
  WriteFileAtomically(path, "kept\n");
  ::chmod(dir.c_str(), 0555);
  if (::access(dir.c_str(), W_OK) == 0) {
    ::chmod(dir.c_str(), 0755);
    std::filesystem::remove_all(dir);
    GTEST_SKIP() << "running as a user who can write to read-only folders (root)";
  }
  EXPECT_THROW(WriteFileAtomically(path, "lost\n"), std::runtime_error);
  ::chmod(dir.c_str(), 0755);
  std::ifstream in(path);
  std::string line;
  std::getline(in, line);
  EXPECT_EQ(line, "kept");
  std::filesystem::remove_all(dir);
}

TEST(AtomicFile, FolderThatIsAFileFailsCleanlyEvenForRoot) {
  const auto file = kinetune::test_support::TestTempPath("kinetune-not-a-folder");
  std::ofstream(file) << "x";
  EXPECT_THROW(WriteFileAtomically((file / "out.csv").string(), "lost\n"), std::runtime_error);
  std::filesystem::remove(file);
}

TEST(AtomicFile, MissingFolderNamesThePath) {
  try {
    WriteFileAtomically("/nonexistent-dir/x.csv", "x");
    FAIL();
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("cannot write '/nonexistent-dir/x.csv'"),
              std::string::npos);
  }
}

}  // namespace
}  // namespace kinetune::toolbox

namespace kinetune::toolbox {
namespace {

// A diverged rollout's CSV: glibc would print a NaN with its sign bit as "-nan"; every NaN is
// "nan", infinities keep their sign, and finite values round-trip.
TEST(TimeSeriesCsv, NonFiniteValuesHaveOneSpelling) {
  TimeSeries s;
  TimeSeriesRow row{};
  row.k = 0;
  row.pose.x = 0.1;
  row.pose.y = -std::numeric_limits<double>::quiet_NaN();
  row.pose.theta = std::numeric_limits<double>::quiet_NaN();
  row.wheels.right = std::numeric_limits<double>::infinity();
  row.wheels.left = -std::numeric_limits<double>::infinity();
  s.rows.push_back(row);
  s.final_pose.x = -std::numeric_limits<double>::quiet_NaN();
  const std::string csv = ToCsv(s, 0.5);
  EXPECT_EQ(csv.find("-nan"), std::string::npos) << csv;
  std::istringstream in(csv);
  std::string header, first, last;
  std::getline(in, header);
  std::getline(in, first);
  std::getline(in, last);
  EXPECT_EQ(first.substr(0, first.find(",0,0,0,0")), "0,0,0.10000000000000001,nan,nan");
  EXPECT_NE(first.find(",inf,-inf,"), std::string::npos) << first;
  EXPECT_EQ(last, "1,0.5,nan,0,0,,,,,,,,,,,,,,,,,,,");
  // Every line has the header's 24 columns.
  for (const std::string& line : {header, first, last}) {
    EXPECT_EQ(std::count(line.begin(), line.end(), ','), 23) << line;
  }
}

}  // namespace
}  // namespace kinetune::toolbox
