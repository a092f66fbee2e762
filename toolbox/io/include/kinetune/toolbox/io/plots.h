#pragma once
// The paper's figures (path vs reference, x/y/theta vs time, tracking errors, wheel speeds,
// linear and angular velocity, convergence) drawn by gnuplot from the CSV files of a design
// folder. gnuplot runs as a subprocess on a generated script, which stays in the folder so that
// a user can restyle the figures. A missing or failing gnuplot is a warning, never an error:
// the numbers are the result, the figures a view of them.

#include <string>
#include <vector>

namespace kinetune::toolbox {

/// One case's time series in the folder, and the prefix of its figure files.
struct PlotCase {
  std::string title;        ///< shown in the figure titles
  std::string series_csv;   ///< file name inside the folder (toolbox::ToCsv format)
  std::string file_prefix;  ///< "" for the first case, "case2-" ...
};

struct PlotRequest {
  std::string folder;                ///< where the CSV files are and the PNGs go
  std::vector<PlotCase> cases;
  std::string history_csv;           ///< iteration,stage,evaluations,best_f,elapsed_s
  std::vector<int> stage_starts;     ///< first iteration of every stage after the first
  double paper_J = 0;                ///< > 0: drawn as a reference line on the convergence plot
  std::string gnuplot = "gnuplot";   ///< program, looked up in PATH
  std::string script_name = "figures.gp";
};

struct PlotResult {
  std::vector<std::string> files;  ///< PNG files written (names inside the folder)
  std::vector<std::string> titles;  ///< caption of each file, same order
  std::string warning;             ///< non-empty when figures were skipped or incomplete
};

/// The gnuplot script for `request` (also written to folder/script_name by WritePlots).
std::string PlotScript(const PlotRequest& request, std::vector<std::string>* files,
                       std::vector<std::string>* titles);

/// Writes the script, runs gnuplot in the folder and checks that every PNG exists.
/// Never throws for a gnuplot problem: the result's warning says what went wrong.
PlotResult WritePlots(const PlotRequest& request);

/// Any figure script: writes `script` to folder/script_name, runs `gnuplot` on it in the
/// folder and checks that each of `files` (with its caption in `titles`) was written. Never
/// throws for a gnuplot problem: the result's warning says what went wrong. (WritePlots is
/// this for the design figures; other reports draw their own figures through it.)
PlotResult RunPlotScript(const std::string& folder, const std::string& script_name,
                         const std::string& script, const std::vector<std::string>& files,
                         const std::vector<std::string>& titles,
                         const std::string& gnuplot = "gnuplot");

}  // namespace kinetune::toolbox
