#include "kinetune/toolbox/study/study_report.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <limits>
#include <set>
#include <sstream>

#include "kinetune/toolbox/io/atomic_file.h"
#include "kinetune/toolbox/study/statistics.h"
#include "kinetune/toolbox/config/study_config.h"
#include "kinetune/toolbox/study/study_results.h"
#include "kinetune/toolbox/io/version.h"

namespace kinetune::toolbox {

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

double JOf(const nlohmann::json& r) {
  return r.contains("J") && r["J"].is_number() ? r["J"].get<double>() : kInf;
}

using CellKey = std::tuple<std::string, std::string, std::string>;  // case, integrator, label

std::string Format(double v) {
  if (!std::isfinite(v)) return "inf";
  char text[32];
  std::snprintf(text, sizeof text, "%.4g", v);
  return text;
}

// Best-so-far J at evaluation counts `grid` from a run's history [[evaluations, best_f]...].
std::vector<double> BestSoFarOnGrid(const nlohmann::json& history, const std::vector<double>& grid) {
  std::vector<double> out(grid.size(), kInf);
  std::size_t h = 0;
  double best = kInf;
  for (std::size_t g = 0; g < grid.size(); ++g) {
    while (h < history.size() && history[h][0].get<double>() <= grid[g]) {
      if (history[h][1].is_number()) best = std::min(best, history[h][1].get<double>());
      ++h;
    }
    out[g] = best;
  }
  return out;
}

std::string Slug(const std::string& text) {
  std::string s;
  for (char c : text) s += std::isalnum(static_cast<unsigned char>(c)) ? c : '-';
  return s;
}

// gnuplot reads the data files written next to the script; returns "" or a warning.
std::string RunGnuplot(const std::string& folder, const std::string& script_name) {
  const std::string command = "cd '" + folder + "' && gnuplot '" + script_name + "' >/dev/null 2>&1";
  if (std::system("command -v gnuplot >/dev/null 2>&1") != 0) {
    return "gnuplot is not installed: figures were not drawn (apt-get install gnuplot-nox)";
  }
  if (std::system(command.c_str()) != 0) return "gnuplot failed on " + script_name;
  return "";
}

}  // namespace

StudyStatistics ComputeStudyStatistics(const std::vector<nlohmann::json>& records,
                                       const std::map<std::string, double>& targets) {
  std::map<CellKey, std::vector<const nlohmann::json*>> cells;
  for (const auto& r : records) {
    cells[{r.value("case", ""), r.value("integrator", ""), r.value("label", "")}].push_back(&r);
  }
  StudyStatistics stats;
  std::map<std::pair<std::string, std::string>, std::vector<std::pair<std::string, std::vector<double>>>>
      groups;
  for (const auto& [key, runs] : cells) {
    CellStatistics c;
    std::tie(c.case_name, c.integrator, c.label) = key;
    std::vector<double> j, evaluations, wall;
    for (const auto* r : runs) {
      j.push_back(JOf(*r));
      evaluations.push_back(r->value("evaluations", 0.0));
      wall.push_back(r->value("wall_time_s", 0.0));
    }
    c.runs = static_cast<int>(j.size());
    c.finite_runs = static_cast<int>(std::count_if(j.begin(), j.end(), [](double v) { return std::isfinite(v); }));
    static_cast<OrderStatistics&>(c) = Describe(j);
    auto t = targets.find(c.case_name);
    c.target = t != targets.end() ? t->second : PaperTarget(c.case_name);
    if (c.target > 0) {
      c.success_rate = static_cast<double>(std::count_if(j.begin(), j.end(), [&](double v) {
                         return v <= c.target;
                       })) / c.runs;
    }
    c.median_evaluations = Median(evaluations);
    c.median_wall_time_s = Median(wall);
    stats.cells.push_back(c);
    groups[{c.case_name, c.integrator}].push_back({c.label, j});
  }
  for (const auto& [group, labels] : groups) {
    std::vector<PairComparison> pairs;
    for (std::size_t a = 0; a < labels.size(); ++a) {
      for (std::size_t b = a + 1; b < labels.size(); ++b) {
        PairComparison p;
        p.case_name = group.first;
        p.integrator = group.second;
        p.label_a = labels[a].first;
        p.label_b = labels[b].first;
        p.p_value = RankSumTest(labels[a].second, labels[b].second).p_value;
        p.a12 = VarghaDelaneyA12(labels[a].second, labels[b].second);
        pairs.push_back(p);
      }
    }
    std::vector<double> raw;
    for (const auto& p : pairs) raw.push_back(p.p_value);
    const std::vector<double> holm = HolmAdjust(raw);
    for (std::size_t i = 0; i < pairs.size(); ++i) pairs[i].p_holm = holm[i];
    stats.pairs.insert(stats.pairs.end(), pairs.begin(), pairs.end());
  }
  return stats;
}

std::string WriteStudyReport(const std::string& results_path, const std::string& folder,
                             const std::map<std::string, double>& targets) {
  nlohmann::json header;
  const std::vector<nlohmann::json> records = StudyResultsFile::ReadRecords(results_path, &header);
  PrepareOutputFolder(folder, "report folder");
  const StudyStatistics stats = ComputeStudyStatistics(records, targets);

  std::ostringstream md;
  md << "# Study " << header.value("study", "?") << "\n\n"
     << "Results: `" << results_path << "` (" << records.size() << " runs, study fingerprint "
     << header.value("fingerprint", "?") << "). Report by kinetune " << kinetune::kVersion
     << ".\n\n## Final J per case, integrator and solver\n\n"
     << "| case | integrator | solver | runs | median J | IQR | best | worst | target | "
        "success | median evaluations | median wall (s) |\n"
     << "|---|---|---|---|---|---|---|---|---|---|---|---|\n";
  std::ostringstream csv;
  csv << "case,integrator,solver,runs,finite_runs,median,q25,q75,best,worst,target,success_rate,"
         "median_evaluations,median_wall_time_s\n";
  for (const auto& c : stats.cells) {
    md << "| " << c.case_name << " | " << c.integrator << " | " << c.label << " | " << c.runs
       << " | " << Format(c.median) << " | " << Format(c.q1) << " - " << Format(c.q3) << " | "
       << Format(c.min) << " | " << Format(c.max) << " | "
       << (c.target > 0 ? Format(c.target) : "-") << " | "
       << (c.target > 0 ? Format(100 * c.success_rate) + "%" : "-") << " | "
       << Format(c.median_evaluations) << " | " << Format(c.median_wall_time_s) << " |\n";
    csv << c.case_name << "," << c.integrator << "," << c.label << "," << c.runs << ","
        << c.finite_runs << "," << Format(c.median) << "," << Format(c.q1) << ","
        << Format(c.q3) << "," << Format(c.min) << "," << Format(c.max) << ","
        << Format(c.target) << "," << Format(c.success_rate) << ","
        << Format(c.median_evaluations) << "," << Format(c.median_wall_time_s) << "\n";
  }
  md << "\n## Pairwise comparisons\n\nTwo-sided Wilcoxon rank-sum test on final J, Holm-adjusted "
        "within each case and integrator; A12 = P(J_a > J_b) + P(J_a = J_b) / 2 (below 0.5: "
        "a tends to reach lower J).\n\n"
     << "| case | integrator | a | b | p | p (Holm) | A12 |\n|---|---|---|---|---|---|---|\n";
  for (const auto& p : stats.pairs) {
    md << "| " << p.case_name << " | " << p.integrator << " | " << p.label_a << " | "
       << p.label_b << " | " << Format(p.p_value) << " | " << Format(p.p_holm) << " | "
       << Format(p.a12) << " |\n";
  }
  WriteFileAtomically((std::filesystem::path(folder) / "statistics.csv").string(), csv.str());

  // Figures: per (case, integrator) a convergence plot, an ECDF and a box plot.
  std::map<std::pair<std::string, std::string>, std::map<std::string, std::vector<const nlohmann::json*>>>
      groups;
  for (const auto& r : records) {
    groups[{r.value("case", ""), r.value("integrator", "")}][r.value("label", "")].push_back(&r);
  }
  std::ostringstream gp;
  gp << "# gnuplot script written by kinetune report; edit and re-run: gnuplot study.gp\n"
     << "set grid\nset key outside right\n";
  std::vector<std::pair<std::string, std::string>> figures;  // file stem, caption
  for (const auto& [group, labels] : groups) {
    const std::string stem = Slug(group.first + "-" + group.second);
    double max_evaluations = 1;
    for (const auto& [label, runs] : labels) {
      for (const auto* r : runs) max_evaluations = std::max(max_evaluations, r->value("evaluations", 0.0));
    }
    std::vector<double> grid;
    for (int g = 0; g <= 100; ++g) grid.push_back(max_evaluations * g / 100.0);
    std::string convergence_plot, ecdf_plot, box_plot;
    int index = 0;
    for (const auto& [label, runs] : labels) {
      ++index;
      const std::string data = stem + "-" + Slug(label);
      // Convergence: median and quartiles of best-so-far J at each grid point.
      std::vector<std::vector<double>> curves;
      for (const auto* r : runs) curves.push_back(BestSoFarOnGrid((*r)["history"], grid));
      std::ostringstream conv;
      conv << "# evaluations median q25 q75\n";
      for (std::size_t g = 0; g < grid.size(); ++g) {
        std::vector<double> at;
        for (const auto& c : curves) at.push_back(c[g]);
        const double med = Median(at);
        if (!std::isfinite(med)) continue;
        conv << grid[g] << " " << med << " " << Quantile(at, 0.25) << " "
             << std::min(Quantile(at, 0.75), 1e300) << "\n";
      }
      WriteFileAtomically((std::filesystem::path(folder) / (data + "-convergence.dat")).string(),
                          conv.str());
      std::vector<double> final_j;
      for (const auto* r : runs) final_j.push_back(JOf(*r));
      std::sort(final_j.begin(), final_j.end());
      std::ostringstream ecdf, box;
      for (std::size_t i = 0; i < final_j.size(); ++i) {
        if (!std::isfinite(final_j[i])) continue;
        ecdf << final_j[i] << " " << static_cast<double>(i + 1) / final_j.size() << "\n";
        box << index << " " << final_j[i] << "\n";
      }
      WriteFileAtomically((std::filesystem::path(folder) / (data + "-final.dat")).string(), ecdf.str());
      WriteFileAtomically((std::filesystem::path(folder) / (data + "-box.dat")).string(), box.str());
      const std::string sep = convergence_plot.empty() ? "" : ", ";
      convergence_plot += sep + "'" + data + "-convergence.dat' using 1:3:4 with filledcurves fs transparent solid 0.2 lc " +
                          std::to_string(index) + " notitle, '" + data +
                          "-convergence.dat' using 1:2 with lines lw 2 lc " +
                          std::to_string(index) + " title '" + label + "'";
      ecdf_plot += sep + "'" + data + "-final.dat' using 1:2 with steps lw 2 lc " +
                   std::to_string(index) + " title '" + label + "'";
      box_plot += sep + "'" + data + "-box.dat' using 1:2 with boxplot lc " +
                  std::to_string(index) + " title '" + label + "'";
    }
    for (const std::string terminal : {"pngcairo size 900,560", "svg size 900,560"}) {
      const std::string ext = terminal.rfind("png", 0) == 0 ? "png" : "svg";
      gp << "set terminal " << terminal << "\n"
         << "set output '" << stem << "-convergence." << ext << "'\n"
         << "set title 'Best-so-far J (median, IQR band): " << group.first << ", " << group.second
         << "'\nset xlabel 'objective evaluations'\nset ylabel 'J'\nset logscale y\n"
         << "plot " << convergence_plot << "\n"
         << "set output '" << stem << "-ecdf." << ext << "'\n"
         << "set title 'ECDF of final J: " << group.first << ", " << group.second << "'\n"
         << "set xlabel 'final J'\nset ylabel 'fraction of runs'\nunset logscale y\nset logscale x\n"
         << "plot " << ecdf_plot << "\nunset logscale x\n"
         << "set output '" << stem << "-box." << ext << "'\n"
         << "set title 'Final J: " << group.first << ", " << group.second << "'\n"
         << "set xlabel 'solver'\nset ylabel 'final J'\nset logscale y\nset xtics ()\n"
         << "set style fill solid 0.3\nset boxwidth 0.5\nset style boxplot outliers pointtype 7\n";
      int tic = 0;
      for (const auto& entry : labels) gp << "set xtics add ('" << entry.first << "' " << ++tic << ")\n";
      gp << "set xrange [0.5:" << tic + 0.5 << "]\nplot " << box_plot
         << "\nunset logscale y\nset xtics auto\nset autoscale x\nunset output\n";
    }
    figures.push_back({stem + "-convergence", "Best-so-far J vs evaluations, " + group.first + ", " + group.second});
    figures.push_back({stem + "-ecdf", "ECDF of final J, " + group.first + ", " + group.second});
    figures.push_back({stem + "-box", "Final J, " + group.first + ", " + group.second});
  }
  WriteFileAtomically((std::filesystem::path(folder) / "study.gp").string(), gp.str());
  const std::string warning = RunGnuplot(folder, "study.gp");
  md << "\n## Figures\n\n";
  if (!warning.empty()) md << "> " << warning << "\n\n";
  for (const auto& [stem, caption] : figures) {
    md << "![" << caption << "](" << stem << ".png)\n\n" << caption << " ([SVG](" << stem << ".svg))\n\n";
  }
  const std::string report = (std::filesystem::path(folder) / "report.md").string();
  WriteFileAtomically(report, md.str());
  return report;
}

}  // namespace kinetune::toolbox
