#include "kinetune/toolbox/robustness/robustness_output.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <stdexcept>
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

// runs.csv, a line per run as the sink gets it; %.17g, so that J reads back exactly.
class RunsCsvSink final : public RunSink {
 public:
  RunsCsvSink(const std::string& file, std::vector<std::string> names)
      : out_(file), file_(file), names_(std::move(names)) {
    if (!out_) throw std::runtime_error("cannot write " + file);
    out_.precision(17);
    out_ << "path,sample,J,max_position_error_m,diverged,left_tube\n";
  }
  void Add(std::size_t path, int sample, const RunOutcome& r) override {
    out_ << names_[path] << "," << sample << ",";
    if (r.diverged) {
      out_ << "inf,inf";
    } else {
      out_ << r.J << "," << r.max_position_error;
    }
    out_ << "," << (r.diverged ? 1 : 0) << "," << (r.left_tube ? 1 : 0) << "\n";
  }
  void Close() {
    out_.close();
    if (!out_) throw std::runtime_error("cannot write " + file_);
  }

 private:
  std::ofstream out_;
  std::string file_;
  std::vector<std::string> names_;
};

// The sorted values' indices the figures' data keep: all of them up to kMaxPlotPoints, else
// that many evenly spaced ones, the first and the last among them.
std::vector<std::size_t> PlotRanks(std::size_t n) {
  std::vector<std::size_t> ranks;
  if (n <= kMaxPlotPoints) {
    for (std::size_t i = 0; i < n; ++i) ranks.push_back(i);
    return ranks;
  }
  for (std::size_t j = 0; j < kMaxPlotPoints; ++j) {
    ranks.push_back(j * (n - 1) / (kMaxPlotPoints - 1));
  }
  return ranks;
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
  const std::size_t samples = static_cast<std::size_t>(result.options.samples);
  std::vector<double> pooled;
  std::size_t pooled_finite = 0;
  for (std::size_t p = 0; p < result.paths.size(); ++p) {
    const PathRobustness& path = result.paths[p];
    // The path's sorted J, its diverged runs (+infinity) last and left out.
    const double* J = result.sorted_J.data() + p * samples;
    std::size_t finite = 0;
    while (finite < samples && std::isfinite(J[finite])) ++finite;
    std::ostringstream data;
    data.precision(17);
    for (const std::size_t i : PlotRanks(finite)) {
      data << J[i] << " " << static_cast<double>(i + 1) / samples << " " << p + 1 << "\n";
    }
    const std::string name = "path" + std::to_string(p + 1) + ".dat";
    WriteFileAtomically((std::filesystem::path(folder) / name).string(), data.str());
    if (finite == 0) continue;
    pooled_finite += finite;
    // The pooled curve: every path's points, thinned again below.
    for (const std::size_t i : PlotRanks(finite)) pooled.push_back(J[i]);
    const std::string sep = ecdf_plot.empty() ? "" : ", ";
    // Many paths: thin untitled lines under the pooled one; a legend of 30 would hide it.
    ecdf_plot += sep + Quote(name) + " using 1:2 with steps " +
                 (many ? "lw 1 lc rgb '#b0b0b0' notitle" : "lw 2 title " + Quote(path.config.name));
    box_plot += sep + Quote(name) + " using (" + std::to_string(p + 1) +
                "):1 with boxplot lc " + std::to_string(p % 8 + 1) + " notitle";
    xtics += (xtics.empty() ? "" : ", ") + Quote(path.config.name) + " " + std::to_string(p + 1);
  }
  if (ecdf_plot.empty()) return "";
  if (result.paths.size() > 1) {
    // Exact when no path was thinned (each path's points are then all its finite runs).
    std::sort(pooled.begin(), pooled.end());
    const double runs = static_cast<double>(samples * result.paths.size());
    std::ostringstream data;
    data.precision(17);
    for (const std::size_t i : PlotRanks(pooled.size())) {
      // The point's rank among all finite runs (its own when nothing was thinned).
      const std::size_t rank = (i + 1) * pooled_finite / pooled.size();
      data << pooled[i] << " " << static_cast<double>(rank) / runs << "\n";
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
  const bool on_plant = !result.plant.is_null();
  out["options"] = result.options.ToJson(on_plant);
  if (on_plant) out["plant"] = result.plant;
  out["overall"] = ToJson(result.overall);
  out["paths"] = nlohmann::json::array();
  for (const PathRobustness& p : result.paths) {
    nlohmann::json path = ToJson(p.stats);
    path["name"] = p.config.name;
    path["nominal_J"] = std::isfinite(p.nominal_J) ? nlohmann::json(p.nominal_J) : nullptr;
    path["nominal_left_tube"] = p.nominal.left_tube;
    if (on_plant) {
      path["model_J"] = std::isfinite(p.model_J) ? nlohmann::json(p.model_J) : nullptr;
    }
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
     << "having left it.\n\n";
  const bool on_plant = !result.plant.is_null();
  if (on_plant) {
    const PlantSpreads& s = o.plant;
    md << "The runs are on the physics plant " << result.plant.value("name", std::string())
       << " (its config is in robustness.json), each sample's plant off it by U[-s, s]: "
       << "chassis mass " << s.chassis_mass.Text() << ", tyre friction "
       << s.tyre_friction.Text() << ", servo time constant " << s.servo_time_constant.Text()
       << ", torque limit " << s.torque_limit.Text()
       << " (a % is relative, else absolute in the parameter's unit); its axle and wheel radii "
       << "are the sample's real robot's. Nominal J is the unperturbed plant's; model J the "
       << "case's on its model.\n\n"
       << "| path | model J | nominal J | median J | 95th pct J | worst J | diverged | left "
       << "tube |\n|---|---:|---:|---:|---:|---:|---:|---:|\n";
  } else {
    md << "| path | nominal J | median J | 95th pct J | worst J | diverged | left tube |\n"
       << "|---|---:|---:|---:|---:|---:|---:|\n";
  }
  int nominal_left = 0;
  for (const PathRobustness& p : result.paths) {
    nominal_left += p.nominal.left_tube ? 1 : 0;
    md << "| " << p.config.name << (p.nominal.left_tube ? " (†)" : "") << " | "
       << (on_plant ? Format(p.model_J) + " | " : std::string()) << Format(p.nominal_J) << " | "
       << Format(p.stats.median_J) << " | " << Format(p.stats.p95_J) << " | "
       << Format(p.stats.worst_J) << " | " << Percent(p.stats.diverged_fraction) << " | "
       << Percent(p.stats.left_tube_fraction) << " |\n";
  }
  md << "| **all " << result.overall.runs << " runs** | | " << (on_plant ? "| " : "")
     << Format(result.overall.median_J) << " | " << Format(result.overall.p95_J) << " | "
     << Format(result.overall.worst_J) << " | "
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

struct RobustnessFolderWriter::Impl {
  Impl(const std::string& folder, const RobustnessOutputOptions& o,
       std::vector<std::string> names)
      : options(o),
        staged(folder, o.force, kRobustnessFolder),
        runs((std::filesystem::path(staged.path()) / "runs.csv").string(), std::move(names)) {}
  RobustnessOutputOptions options;
  StagedFolder staged;
  RunsCsvSink runs;
};

RobustnessFolderWriter::RobustnessFolderWriter(const std::string& folder,
                                               const RobustnessOutputOptions& options,
                                               std::vector<std::string> path_names)
    : impl_(std::make_unique<Impl>(folder, options, std::move(path_names))) {}

RobustnessFolderWriter::~RobustnessFolderWriter() = default;

RunSink& RobustnessFolderWriter::runs() { return impl_->runs; }

std::vector<std::string> RobustnessFolderWriter::Finish(const RobustnessResult& result,
                                                        std::string* written) {
  std::vector<std::string> warnings;
  const RobustnessOutputOptions& options = impl_->options;
  StagedFolder& staged = impl_->staged;
  const std::filesystem::path dir(staged.path());
  impl_->runs.Close();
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
