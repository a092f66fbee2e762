#include <sys/stat.h>
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>

#include <gtest/gtest.h>

#include "kinetune/toolbox/atomic_file.h"
#include "kinetune/toolbox/config_error.h"
#include "kinetune/toolbox/weights_io.h"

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
  EXPECT_EQ(ErrorOf("{\"w\": []}"), "w.txt: a JSON object must hold the field \"weights\" (an array)");
  EXPECT_NE(ErrorOf("[0.1,").find("not valid JSON"), std::string::npos);
  EXPECT_THROW(LoadWeightsFile("/nonexistent/w.txt"), ConfigError);
}

TEST(AtomicFile, WritesAndReplaces) {
  const auto dir = std::filesystem::temp_directory_path() / "kinetune-atomic-test";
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
  const auto dir = std::filesystem::temp_directory_path() / "kinetune-readonly-test";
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
  const auto file = std::filesystem::temp_directory_path() / "kinetune-not-a-folder";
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
