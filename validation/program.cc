#include "program.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <iomanip>
#include <iostream>
#include <sstream>
#include <stdexcept>

#include "kinetune/toolbox/config/case_config.h"

#ifndef KINETUNE_VALIDATION_RESULTS_DIR
#define KINETUNE_VALIDATION_RESULTS_DIR "validation/results"
#endif

namespace kinetune::validation {

std::string DefaultResultsDir() { return KINETUNE_VALIDATION_RESULTS_DIR; }

void AddStudyOptions(CLI::App& app, StudyCommandLine& cli, const std::string& outputs) {
  app.add_option("--seeds", cli.seeds, "seeds 1..N");
  app.add_option("--threads", cli.threads, "worker threads (runs in parallel)");
  app.add_option("--out-dir", cli.out_dir, "where " + outputs + " are written");
}

std::vector<toolbox::GridRecord> RunOverSeeds(const toolbox::Grid& grid,
                                              const StudyCommandLine& cli, bool quiet) {
  return toolbox::RunGrid(grid, toolbox::GridRuns(grid, toolbox::SeedRange(cli.seeds)),
                          {.threads = cli.threads, .progress = quiet ? nullptr : &std::cerr});
}

std::vector<toolbox::NamedProblem> PaperCases() {
  return {toolbox::CaseProblem(toolbox::PresetCase("paper-circle")),
          toolbox::CaseProblem(toolbox::PresetCase("paper-lemniscate"))};
}

void ParseAssignment(const std::string& assignment, solvers::OptionMap* map) {
  const std::size_t eq = assignment.find('=');
  if (eq == std::string::npos || eq == 0) {
    throw std::invalid_argument("option '" + assignment + "': expected key=value");
  }
  const std::string key = assignment.substr(0, eq);
  const std::string value = assignment.substr(eq + 1);
  if (value == "true" || value == "false") {
    (*map)[key] = value == "true";
    return;
  }
  char* end = nullptr;
  const double d = std::strtod(value.c_str(), &end);
  if (!value.empty() && end == value.c_str() + value.size()) {
    (*map)[key] = d;
    return;
  }
  (*map)[key] = value;
}

std::string Fmt(double v, int significant) {
  if (!std::isfinite(v)) return v > 0 ? "inf" : (v < 0 ? "-inf" : "nan");
  if (v == 0.0) return "0";
  const double a = std::fabs(v);
  std::ostringstream os;
  if (a >= 1e-3 && a < 1e6) {
    const int digits_before = a >= 1.0 ? static_cast<int>(std::floor(std::log10(a))) + 1 : 0;
    int decimals = significant - digits_before;
    if (a < 1.0) decimals = significant - 1 - static_cast<int>(std::floor(std::log10(a)));
    os << std::fixed << std::setprecision(std::max(0, decimals)) << v;
  } else {
    os << std::scientific << std::setprecision(significant - 1) << v;
  }
  return os.str();
}

std::string Format(double v, const char* conversion) {
  char buffer[64];
  std::snprintf(buffer, sizeof(buffer), conversion, v);
  return buffer;
}

std::string Table::Markdown() const {
  std::ostringstream os;
  auto line = [&os](const std::vector<std::string>& cells) {
    os << "|";
    for (const std::string& c : cells) os << " " << c << " |";
    os << "\n";
  };
  line(header_);
  os << "|";
  for (std::size_t i = 0; i < header_.size(); ++i) os << (i == 0 ? " --- |" : " ---: |");
  os << "\n";
  for (const auto& row : rows_) line(row);
  return os.str();
}

}  // namespace kinetune::validation
