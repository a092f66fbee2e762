// Labels are names, not markup: every gnuplot terminal kinetune sets is noenhanced,
// so that "cfa_abc" or a case called "paper_circle" is drawn as written, and no label uses
// enhanced-text markup such as {/Symbol q}.

#include <gtest/gtest.h>

#include <sstream>

#include "kinetune/toolbox/io/plots.h"

namespace kinetune::toolbox {
namespace {

TEST(PlotLabels, DesignFiguresAreNoenhancedAndUseNoMarkup) {
  PlotRequest request;
  request.cases = {{"paper_circle", "timeseries.csv", ""}};
  request.history_csv = "history.csv";
  std::vector<std::string> files, titles;
  const std::string gp = PlotScript(request, &files, &titles);
  int terminals = 0;
  std::istringstream lines(gp);
  for (std::string line; std::getline(lines, line);) {
    const std::size_t at = line.find("set terminal");
    if (at == std::string::npos) continue;
    ++terminals;
    EXPECT_NE(line.find("noenhanced"), std::string::npos) << line;
  }
  EXPECT_EQ(terminals, 2);  // pngcairo, and the png fallback
  EXPECT_EQ(gp.find("{/"), std::string::npos);
  EXPECT_NE(gp.find("'paper_circle: robot path vs reference (x-y)'"), std::string::npos);
  EXPECT_NE(gp.find("e_θ (rad)"), std::string::npos);
}

}  // namespace
}  // namespace kinetune::toolbox
