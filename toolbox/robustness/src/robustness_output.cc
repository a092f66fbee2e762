#include "kinetune/toolbox/robustness/robustness_output.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <sstream>

#include "kinetune/toolbox/io/atomic_file.h"
#include "kinetune/toolbox/io/plots.h"
#include "kinetune/toolbox/io/staged_folder.h"
#include "kinetune/toolbox/io/version.h"

namespace kinetune::toolbox {

namespace {

const FolderKind kRobustnessFolder{"robustness evaluation", {"robustness.json"}};

std::string Format(double v) {
  if (!std::isfinite(v)) return "diverged";
  char buffer[32];
  std::snprintf(buffer, sizeof buffer, "%.4g", v);
  return buffer;
}

std::string Percent(double fraction) {
  char buffer[32];
  std::snprintf(buffer, sizeof buffer, "%.1f %%", 100.0 * fraction);
  return buffer;
}

// gnuplot string literal in single quotes.
std::string Quote(const std::string& s) {
  std::string out = "'";
  for (char c : s) out += c == '\'' ? std::string("''") : std::string(1, c);
  return out + "'";
}

std::string RunsCsv(const RobustnessResult& result) {
  std::ostringstream os;
  os.precision(17);
  os << "path,sample,J,max_position_error_m,diverged,left_tube\n";
  for (std::size_t p = 0; p < result.paths.size(); ++p) {
    const PathRobustness& path = result.paths[p];
    for (std::size_t i = 0; i < path.runs.size(); ++i) {
      const RunOutcome& r = path.runs[i];
      os << path.config.name << "," << i << ",";
      if (r.diverged) {
        os << "inf,inf";
      } else {
        os << r.J << "," << r.max_position_error;
      }
      os << "," << (r.diverged ? 1 : 0) << "," << (r.left_tube ? 1 : 0) << "\n";
    }
  }
  return os.str();
}

// The figures' data: per path, its finite J sorted with their ECDF level (over all runs, so
// diverged runs keep the curve below 1), and a box-plot column.
std::string PlotScriptAndData(const RobustnessResult& result, const std::string& folder,
                              std::vector<std::string>* files, std::vector<std::string>* titles) {
  std::ostringstream gp;
  gp << "# gnuplot script written by kinetune robustness; edit and re-run: gnuplot robustness.gp\n"
     << "set encoding utf8\nset grid\nset key noenhanced\n";
  std::string ecdf_plot, box_plot, xtics;
  const bool many = result.paths.size() > 8;
  std::vector<double> pooled;
  std::size_t pooled_runs = 0;
  for (std::size_t p = 0; p < result.paths.size(); ++p) {
    const PathRobustness& path = result.paths[p];
    std::vector<double> J;
    for (const RunOutcome& r : path.runs) {
      if (!r.diverged) J.push_back(r.J);
    }
    pooled.insert(pooled.end(), J.begin(), J.end());
    pooled_runs += path.runs.size();
    std::sort(J.begin(), J.end());
    std::ostringstream data;
    data.precision(17);
    for (std::size_t i = 0; i < J.size(); ++i) {
      data << J[i] << " " << static_cast<double>(i + 1) / path.runs.size() << " " << p + 1
           << "\n";
    }
    const std::string name = "path" + std::to_string(p + 1) + ".dat";
    WriteFileAtomically((std::filesystem::path(folder) / name).string(), data.str());
    if (J.empty()) continue;
    const std::string sep = ecdf_plot.empty() ? "" : ", ";
    // Many paths: thin untitled lines under the pooled curve; a legend of 30 would hide it.
    ecdf_plot += sep + Quote(name) + " using 1:2 with steps " +
                 (many ? "lw 1 lc rgb '#b0b0b0' notitle" : "lw 2 title " + Quote(path.config.name));
    box_plot += sep + Quote(name) + " using (" + std::to_string(p + 1) +
                "):1 with boxplot lc " + std::to_string(p % 8 + 1) + " notitle";
    xtics += (xtics.empty() ? "" : ", ") + Quote(path.config.name) + " " + std::to_string(p + 1);
  }
  if (ecdf_plot.empty()) return "";
  if (result.paths.size() > 1) {
    std::sort(pooled.begin(), pooled.end());
    std::ostringstream data;
    data.precision(17);
    for (std::size_t i = 0; i < pooled.size(); ++i) {
      data << pooled[i] << " " << static_cast<double>(i + 1) / pooled_runs << "\n";
    }
    WriteFileAtomically((std::filesystem::path(folder) / "all.dat").string(), data.str());
    ecdf_plot += ", 'all.dat' using 1:2 with steps lw 3 lc rgb 'black' title 'all paths'";
  }
  const int width = std::max(960, 28 * static_cast<int>(result.paths.size()) + 200);
  for (const char* ext : {"png", "svg"}) {
    const std::string size = std::to_string(width) + ",640";
    const std::string terminal = std::string(ext) == "png"
        ? "if (strstrt(GPVAL_TERMINALS, 'pngcairo') > 0) { set terminal pngcairo size " + size +
              " noenhanced font 'Sans,11' } else { set terminal png size " + size +
              " noenhanced }\n"
        : "set terminal svg size " + size + " noenhanced font 'Sans,11'\n";
    gp << "\n" << terminal;
    const std::string ecdf = std::string("robustness-ecdf.") + ext;
    gp << "set output " << Quote(ecdf) << "\nset title 'ECDF of J, "
       << result.options.samples << " perturbed runs per path'\n"
       << (many ? "set key inside right bottom\n" : "set key outside right top\n")
       << "set logscale x\nset xlabel 'J'\nset ylabel 'fraction of runs with J <= x'\n"
       << "set yrange [0:1.02]\nplot " << ecdf_plot << "\nunset logscale x\nset yrange [*:*]\n";
    const std::string box = std::string("robustness-box.") + ext;
    gp << "set output " << Quote(box) << "\nset title 'J per path over "
       << result.options.samples << " perturbed runs (finite runs)'\n"
       << "set style fill solid 0.3\nset boxwidth 0.5\nset style boxplot outliers pointtype 7\n"
       << "set logscale y\nset xlabel ''\nset ylabel 'J'\nset bmargin 12\nset xtics (" << xtics
       << ") rotate by 90 right\nset xrange [0.3:" << result.paths.size() + 0.7 << "]\nplot "
       << box_plot << "\nunset logscale y\nset xtics autofreq norotate\nset xrange [*:*]\n"
       << "set bmargin\n";
    files->push_back(ecdf);
    titles->push_back("ECDF of J per path");
    files->push_back(box);
    titles->push_back("box plot of J per path");
  }
  gp << "set output\n";
  return gp.str();
}

}  // namespace

void CheckRobustnessFolder(const std::string& folder, bool force) {
  CheckReplaceableFolder(folder, force, kRobustnessFolder);
}

nlohmann::json RobustnessJson(const RobustnessResult& result,
                              const std::string& controller_file) {
  nlohmann::json out;
  out["kinetune_version"] = kVersion;
  out["controller"] = controller_file;
  out["seed"] = result.options.seed;
  out["samples"] = result.options.samples;
  out["options"] = result.options.ToJson();
  out["overall"] = ToJson(result.overall);
  out["paths"] = nlohmann::json::array();
  for (const PathRobustness& p : result.paths) {
    nlohmann::json path = ToJson(p.stats);
    path["name"] = p.config.name;
    path["nominal_J"] = std::isfinite(p.nominal_J) ? nlohmann::json(p.nominal_J) : nullptr;
    path["nominal_left_tube"] = p.nominal.left_tube;
    path["config"] = p.config.ToJson();
    out["paths"].push_back(path);
  }
  return out;
}

std::string RobustnessMarkdown(const RobustnessResult& result, const std::string& controller_file,
                               const std::vector<std::string>& figures) {
  const RobustnessOptions& o = result.options;
  std::ostringstream md;
  md << "# Robustness of " << controller_file << "\n\n"
     << o.samples << " Monte Carlo samples per path, seed " << o.seed << " (kinetune "
     << kVersion << "). Each sample is one real robot, the same on every path: start off the "
     << "case's by U[-" << o.position_offset_m << ", " << o.position_offset_m << "] m in x and y "
     << "and U[-" << o.heading_offset_rad << ", " << o.heading_offset_rad << "] rad in heading; "
     << "axle length off by up to " << 100 * o.axle_length_error << " %, each wheel radius by "
     << "up to " << 100 * o.wheel_radius_error << " %; pose measurement noise sigma "
     << o.pose_noise_position_m << " m / " << o.pose_noise_heading_rad << " rad; wheel-speed "
     << "noise sigma " << o.wheel_speed_noise_mps << " m/s. J is eq. 38 of the true pose. A run "
     << "leaves the tube when its position error, once within " << o.tube_radius_m
     << " m of the path, exceeds it again, or never comes within it; diverged runs count as "
     << "having left it.\n\n"
     << "| path | nominal J | median J | 95th pct J | worst J | diverged | left tube |\n"
     << "|---|---:|---:|---:|---:|---:|---:|\n";
  int nominal_left = 0;
  for (const PathRobustness& p : result.paths) {
    nominal_left += p.nominal.left_tube ? 1 : 0;
    md << "| " << p.config.name << (p.nominal.left_tube ? " (†)" : "") << " | "
       << Format(p.nominal_J) << " | "
       << Format(p.stats.median_J) << " | " << Format(p.stats.p95_J) << " | "
       << Format(p.stats.worst_J) << " | " << Percent(p.stats.diverged_fraction) << " | "
       << Percent(p.stats.left_tube_fraction) << " |\n";
  }
  md << "| **all " << result.overall.runs << " runs** | | " << Format(result.overall.median_J)
     << " | " << Format(result.overall.p95_J) << " | " << Format(result.overall.worst_J) << " | "
     << Percent(result.overall.diverged_fraction) << " | "
     << Percent(result.overall.left_tube_fraction) << " |\n\n";
  if (nominal_left > 0) {
    md << "(†) " << nominal_left
       << " path(s) where the unperturbed run itself leaves the tube.\n\n";
  }
  for (const std::string& f : figures) {
    if (f.size() > 4 && f.substr(f.size() - 4) == ".png") md << "![" << f << "](" << f << ")\n\n";
  }
  md << "Every run is in runs.csv; the numbers above are in robustness.json.\n";
  return md.str();
}

std::vector<std::string> WriteRobustnessOutput(const RobustnessResult& result,
                                               const std::string& folder,
                                               const RobustnessOutputOptions& options,
                                               std::string* written) {
  std::vector<std::string> warnings;
  StagedFolder staged(folder, options.force, kRobustnessFolder);
  const std::filesystem::path dir(staged.path());
  WriteFileAtomically((dir / "runs.csv").string(), RunsCsv(result));
  std::vector<std::string> figures;
  if (options.figures) {
    std::vector<std::string> files, titles;
    const std::string script = PlotScriptAndData(result, staged.path(), &files, &titles);
    if (!script.empty()) {
      const PlotResult plots = RunPlotScript(staged.path(), "robustness.gp", script, files, titles);
      if (!plots.warning.empty()) warnings.push_back(plots.warning);
      figures = plots.files;
    }
  }
  WriteFileAtomically((dir / "robustness.json").string(),
                      RobustnessJson(result, options.controller_file).dump(2) + "\n");
  WriteFileAtomically((dir / "robustness.md").string(),
                      RobustnessMarkdown(result, options.controller_file, figures));
  staged.Commit();
  if (written != nullptr) *written = staged.target();
  return warnings;
}

}  // namespace kinetune::toolbox
