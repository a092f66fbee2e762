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
std::vector<double> BestSoFarOnGrid(const nlohmann::json& history,
                                    const std::vector<double>& grid) {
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

// Counts as integers ("19230", not "1.923e+04"); a median of an even count may end in .5.
std::string FormatCount(double v) {
  if (!std::isfinite(v)) return "inf";
  char text[32];
  if (v == std::floor(v)) {
    std::snprintf(text, sizeof text, "%.0f", v);
  } else {
    std::snprintf(text, sizeof text, "%.1f", v);
  }
  return text;
}

// A gnuplot string literal: labels are names, shown as written (noenhanced is set on every
// terminal), so only the quote itself needs doubling.
std::string GpQuote(const std::string& text) {
  std::string out = "'";
  for (char c : text) out += c == '\'' ? std::string("''") : std::string(1, c);
  return out + "'";
}

double FirstBest(const nlohmann::json& r) {
  if (!r.contains("history") || !r["history"].is_array() || r["history"].empty()) return kInf;
  const nlohmann::json& first = r["history"][0];
  return first.size() > 1 && first[1].is_number() ? first[1].get<double>() : kInf;
}

ProfileHistory HistoryOf(const nlohmann::json& r) {
  ProfileHistory h;
  if (!r.contains("history") || !r["history"].is_array()) return h;
  double best = kInf;
  for (const auto& e : r["history"]) {
    if (e.size() > 1 && e[1].is_number()) best = std::min(best, e[1].get<double>());
    h.emplace_back(e[0].get<double>(), best);
  }
  return h;
}

bool UnderBudget(const nlohmann::json& r) {
  const std::string t = r.value("termination", "");
  if (t == "budget_exhausted" || t == "time_limit") return false;
  const double budget = r.value("budget", 0.0);
  return budget <= 0 || r.value("evaluations", 0.0) < budget;
}

std::string Slug(const std::string& text) {
  std::string s;
  for (char c : text) s += std::isalnum(static_cast<unsigned char>(c)) ? c : '-';
  return s;
}

// gnuplot reads the data files written next to the script; returns "" or a warning.
std::string RunGnuplot(const std::string& folder, const std::string& script_name) {
  const std::string command =
      "cd '" + folder + "' && gnuplot '" + script_name + "' >/dev/null 2>&1";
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
  std::map<std::pair<std::string, std::string>,
           std::vector<std::pair<std::string, std::vector<double>>>>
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
    c.finite_runs = static_cast<int>(
        std::count_if(j.begin(), j.end(), [](double v) { return std::isfinite(v); }));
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
    c.budget = runs.front()->value("budget", std::int64_t{0});
    c.time_limit_s = runs.front()->value("time_limit_s", 0.0);
    for (const auto* r : runs) {
      if (!UnderBudget(*r)) continue;
      ++c.under_budget;
      ++c.under_budget_reasons[r->value("termination", "?")];
      if (c.under_budget_message.empty()) c.under_budget_message = r->value("message", "");
    }
    for (double fraction : kAnytimeFractions) {
      if (c.budget <= 0) {
        c.anytime.push_back(std::numeric_limits<double>::quiet_NaN());
        continue;
      }
      const std::vector<double> at = {fraction * static_cast<double>(c.budget)};
      std::vector<double> values;
      for (const auto* r : runs) values.push_back(BestSoFarOnGrid((*r)["history"], at)[0]);
      c.anytime.push_back(Median(values));
    }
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

std::vector<ProfileTable> StudyProfileTables(const std::vector<nlohmann::json>& records,
                                             const std::vector<double>& tolerances) {
  std::set<std::string> labels;
  // (case, integrator) -> its runs; problem "case/integrator/seed index" -> label -> run
  std::map<std::pair<std::string, std::string>, std::vector<const nlohmann::json*>> groups;
  std::map<std::string, std::map<std::string, const nlohmann::json*>> problems;
  std::map<std::string, std::pair<std::string, std::string>> group_of;
  for (const auto& r : records) {
    const std::string label = r.value("label", "");
    const auto group = std::make_pair(r.value("case", ""), r.value("integrator", ""));
    const std::string problem =
        group.first + "/" + group.second + "/" + std::to_string(r.value("seed_index", 0));
    labels.insert(label);
    groups[group].push_back(&r);
    problems[problem][label] = &r;
    group_of[problem] = group;
  }
  // f_0 and f_L per (case, integrator), common to every solver.
  std::map<std::pair<std::string, std::string>, std::pair<double, double>> reference;
  for (const auto& [group, runs] : groups) {
    std::vector<double> starts;
    double low = kInf, bound = kInf;
    for (const auto* r : runs) {
      const double f0 = FirstBest(*r);
      if (std::isfinite(f0)) starts.push_back(f0);
      low = std::min(low, JOf(*r));
      if (r->contains("open_loop_bound") && (*r)["open_loop_bound"].is_number()) {
        bound = std::min(bound, (*r)["open_loop_bound"].get<double>());
      }
    }
    // The open-loop bound when the runs recorded it (no controller scores lower), else the
    // best any run found (Moré and Wild's f_L).
    if (std::isfinite(bound)) low = std::min(low, bound);
    reference[group] = {starts.empty() ? kInf : Median(starts), low};
  }
  std::vector<ProfileTable> tables;
  for (double tolerance : tolerances) {
    ProfileTable t;
    t.solvers.assign(labels.begin(), labels.end());
    for (const auto& [problem, runs] : problems) {
      const auto [f0, low] = reference[group_of[problem]];
      const double threshold = ConvergenceThreshold(f0, low, tolerance);
      std::vector<double> row;
      for (const std::string& label : t.solvers) {
        auto it = runs.find(label);
        row.push_back(it == runs.end() || !std::isfinite(threshold)
                          ? kInf
                          : EvaluationsToSolve(HistoryOf(*it->second), threshold));
      }
      t.problems.push_back(problem);
      t.cost.push_back(std::move(row));
    }
    tables.push_back(std::move(t));
  }
  return tables;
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
     << ".\n\n";
  if (header.contains("machine")) md << "Machine: " << header.value("machine", "?") << ".\n\n";
  md << "The budget binds: a run ends when its budget (evaluations, or wall time) is spent, "
        "unless it stops for a reason of its own, listed under \"Runs under budget\". "
        "Iteration caps the solver entries do not set are lifted.\n\n"
     << "## Final J per case, integrator and solver\n\n"
     << "| case | integrator | solver | runs | median J | IQR | best | worst | target | "
        "success | budget | median evaluations | under budget | median wall (s) |\n"
     << "|---|---|---|---|---|---|---|---|---|---|---|---|---|---|\n";
  std::ostringstream csv;
  csv << "case,integrator,solver,runs,finite_runs,median,q25,q75,best,worst,target,success_rate,"
         "budget,median_evaluations,under_budget,median_wall_time_s";
  for (double fraction : kAnytimeFractions)
    csv << ",median_J_at_" << std::lround(100 * fraction) << "pct";
  csv << "\n";
  auto budget_text = [](const CellStatistics& c) {
    std::string text = c.budget > 0 ? FormatCount(static_cast<double>(c.budget)) : "";
    if (c.time_limit_s > 0) text += (text.empty() ? "" : " + ") + Format(c.time_limit_s) + " s";
    return text.empty() ? std::string("-") : text;
  };
  for (const auto& c : stats.cells) {
    md << "| " << c.case_name << " | " << c.integrator << " | " << c.label << " | " << c.runs
       << " | " << Format(c.median) << " | " << Format(c.q1) << " - " << Format(c.q3) << " | "
       << Format(c.min) << " | " << Format(c.max) << " | "
       << (c.target > 0 ? Format(c.target) : "-") << " | "
       << (c.target > 0 ? Format(100 * c.success_rate) + "%" : "-") << " | " << budget_text(c)
       << " | " << FormatCount(c.median_evaluations) << " | "
       << (c.under_budget > 0 ? "**" + std::to_string(c.under_budget) + "**" : "0") << " | "
       << Format(c.median_wall_time_s) << " |\n";
    csv << c.case_name << "," << c.integrator << "," << c.label << "," << c.runs << ","
        << c.finite_runs << "," << Format(c.median) << "," << Format(c.q1) << ","
        << Format(c.q3) << "," << Format(c.min) << "," << Format(c.max) << ","
        << Format(c.target) << "," << Format(c.success_rate) << "," << c.budget << ","
        << FormatCount(c.median_evaluations) << "," << c.under_budget << ","
        << Format(c.median_wall_time_s);
    for (double j : c.anytime) csv << "," << (std::isnan(j) ? std::string("") : Format(j));
    csv << "\n";
  }

  md << "\n## Runs under budget\n\n";
  bool any_under = false;
  for (const auto& c : stats.cells) any_under = any_under || c.under_budget > 0;
  if (!any_under) {
    md << "Every run spent its budget.\n";
  } else {
    md << "Runs that ended with budget left, for a reason of their own (the termination of "
          "each, and the message of the first).\n\n"
       << "| case | integrator | solver | runs under budget | reasons | first message |\n"
       << "|---|---|---|---|---|---|\n";
    for (const auto& c : stats.cells) {
      if (c.under_budget == 0) continue;
      std::string reasons;
      for (const auto& [reason, n] : c.under_budget_reasons) {
        reasons += (reasons.empty() ? "" : ", ") + reason + " " + std::to_string(n);
      }
      std::string message = c.under_budget_message;
      for (char& ch : message) {
        if (ch == '|' || ch == '\n') ch = ' ';
      }
      md << "| " << c.case_name << " | " << c.integrator << " | " << c.label << " | "
         << c.under_budget << " of " << c.runs << " | " << reasons << " | " << message << " |\n";
    }
  }

  // The iteration caps that bound each solver entry (only those it set, since a budget lifts
  // the defaults), from the options every run recorded.
  md << "\n## Solver settings that stop a run\n\n"
     << "| solver | name | iteration caps and stop rules in force |\n|---|---|---|\n";
  std::map<std::string, const nlohmann::json*> first_of_label;
  for (const auto& r : records) first_of_label.try_emplace(r.value("label", ""), &r);
  for (const auto& [label, r] : first_of_label) {
    std::string rules;
    if (r->contains("options") && (*r)["options"].is_object()) {
      for (const auto& [key, value] : (*r)["options"].items()) {
        const bool cap = key == "max_iterations" || key.ends_with(".max_iterations");
        const bool target = key == "target_f" && value.is_number() &&
                            std::isfinite(value.get<double>());
        if ((cap && value.is_number() && value.get<double>() > 0) || target) {
          rules += (rules.empty() ? "" : ", ") + key + " = " +
                   (cap ? FormatCount(value.get<double>()) : Format(value.get<double>()));
        }
      }
    }
    md << "| " << label << " | " << r->value("solver", "") << " | "
       << (rules.empty() ? std::string("none: the budget") : rules) << " |\n";
  }

  md << "\n## Anytime: median best-so-far J at fractions of the budget\n\n"
     << "| case | integrator | solver |";
  for (double fraction : kAnytimeFractions) md << " " << std::lround(100 * fraction) << "% |";
  md << "\n|---|---|---|";
  for (std::size_t i = 0; i < kAnytimeFractions.size(); ++i) md << "---|";
  md << "\n";
  for (const auto& c : stats.cells) {
    md << "| " << c.case_name << " | " << c.integrator << " | " << c.label << " |";
    for (double j : c.anytime) md << " " << (std::isnan(j) ? std::string("-") : Format(j)) << " |";
    md << "\n";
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
  std::map<std::pair<std::string, std::string>,
           std::map<std::string, std::vector<const nlohmann::json*>>>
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
      for (const auto* r : runs)
        max_evaluations = std::max(max_evaluations, r->value("evaluations", 0.0));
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
      WriteFileAtomically((std::filesystem::path(folder) / (data + "-final.dat")).string(),
                          ecdf.str());
      WriteFileAtomically((std::filesystem::path(folder) / (data + "-box.dat")).string(),
                          box.str());
      const std::string sep = convergence_plot.empty() ? "" : ", ";
      convergence_plot +=
          sep + "'" + data +
          "-convergence.dat' using 1:3:4 with filledcurves fs transparent solid 0.2 lc " +
          std::to_string(index) + " notitle, '" + data +
          "-convergence.dat' using 1:2 with lines lw 2 lc " + std::to_string(index) + " title " +
          GpQuote(label);
      ecdf_plot += sep + "'" + data + "-final.dat' using 1:2 with steps lw 2 lc " +
                   std::to_string(index) + " title " + GpQuote(label);
      box_plot += sep + "'" + data + "-box.dat' using 1:2 with boxplot lc " +
                  std::to_string(index) + " title " + GpQuote(label);
    }
    for (const std::string terminal :
         {"pngcairo size 900,560 noenhanced", "svg size 900,560 noenhanced"}) {
      const std::string ext = terminal.rfind("png", 0) == 0 ? "png" : "svg";
      gp << "set terminal " << terminal << "\n"
         << "set output '" << stem << "-convergence." << ext << "'\n"
         << "set title "
         << GpQuote("Best-so-far J (median, IQR band): " + group.first + ", " + group.second)
         << "\nset xlabel 'objective evaluations'\nset ylabel 'J'\nset logscale y\n"
         << "plot " << convergence_plot << "\n"
         << "set output '" << stem << "-ecdf." << ext << "'\n"
         << "set title " << GpQuote("ECDF of final J: " + group.first + ", " + group.second) << "\n"
         << "set xlabel 'final J'\nset ylabel 'fraction of runs'\n"
         << "unset logscale y\nset logscale x\n"
         << "plot " << ecdf_plot << "\nunset logscale x\n"
         << "set output '" << stem << "-box." << ext << "'\n"
         << "set title " << GpQuote("Final J: " + group.first + ", " + group.second) << "\n"
         << "set xlabel 'solver'\nset ylabel 'final J'\nset logscale y\nset xtics ()\n"
         << "set style fill solid 0.3\nset boxwidth 0.5\nset style boxplot outliers pointtype 7\n";
      int tic = 0;
      for (const auto& entry : labels)
        gp << "set xtics add (" << GpQuote(entry.first) << " " << ++tic << ")\n";
      gp << "set xrange [0.5:" << tic + 0.5 << "]\nplot " << box_plot
         << "\nunset logscale y\nset xtics auto\nset autoscale x\nunset output\n";
    }
    figures.push_back({stem + "-convergence",
                       "Best-so-far J vs evaluations, " + group.first + ", " + group.second});
    figures.push_back({stem + "-ecdf", "ECDF of final J, " + group.first + ", " + group.second});
    figures.push_back({stem + "-box", "Final J, " + group.first + ", " + group.second});
  }
  // Performance and data profiles over every problem of the study (profiles.h).
  const std::vector<double> tolerances = {1e-2, 1e-3};
  const std::vector<ProfileTable> tables = StudyProfileTables(records, tolerances);
  std::ostringstream profile_md;
  double max_budget = 1;
  for (const auto& r : records) {
    max_budget = std::max({max_budget, r.value("budget", 0.0), r.value("evaluations", 0.0)});
  }
  for (std::size_t k = 0; k < tables.size() && !records.empty(); ++k) {
    const ProfileTable& t = tables[k];
    char tol[16];
    std::snprintf(tol, sizeof tol, "%g", tolerances[k]);
    const std::string stem = std::string("profile-tol") + tol;
    double max_ratio = 2;
    for (int sv = 0; sv < static_cast<int>(t.solvers.size()); ++sv) {
      for (double r : PerformanceRatios(t, sv)) max_ratio = std::max(max_ratio, 1.25 * r);
    }
    std::string performance_plot, data_plot;
    profile_md << "\nTolerance " << tol << " (" << t.problems.size()
               << " problems): solved with the fewest evaluations (rho(1)), solved at all "
                  "(rho at the largest ratio), and solved within 10/25/50/100% of the largest "
                  "budget.\n\n| solver | rho(1) | solved |";
    for (double fraction : kAnytimeFractions)
      profile_md << " d(" << std::lround(100 * fraction) << "%) |";
    profile_md << "\n|---|---|---|---|---|---|---|\n";
    for (int sv = 0; sv < static_cast<int>(t.solvers.size()); ++sv) {
      const std::string data = stem + "-" + Slug(t.solvers[sv]);
      std::ostringstream perf, dat;
      const std::vector<double> ratios = PerformanceRatios(t, sv);
      perf << "1 " << PerformanceProfile(t, sv, 1.0) << "\n";
      for (double r : ratios) perf << r << " " << PerformanceProfile(t, sv, r) << "\n";
      perf << max_ratio << " " << PerformanceProfile(t, sv, max_ratio) << "\n";
      std::vector<double> costs;
      for (const auto& row : t.cost) {
        if (std::isfinite(row[sv])) costs.push_back(row[sv]);
      }
      std::sort(costs.begin(), costs.end());
      dat << "0 " << DataProfile(t, sv, 0) << "\n";
      for (double c : costs) dat << c << " " << DataProfile(t, sv, c) << "\n";
      dat << max_budget << " " << DataProfile(t, sv, max_budget) << "\n";
      WriteFileAtomically((std::filesystem::path(folder) / (data + "-performance.dat")).string(),
                          perf.str());
      WriteFileAtomically((std::filesystem::path(folder) / (data + "-data.dat")).string(),
                          dat.str());
      const std::string sep = performance_plot.empty() ? "" : ", ";
      performance_plot += sep + "'" + data + "-performance.dat' using 1:2 with steps lw 2 lc " +
                          std::to_string(sv + 1) + " title " + GpQuote(t.solvers[sv]);
      data_plot += sep + "'" + data + "-data.dat' using 1:2 with steps lw 2 lc " +
                   std::to_string(sv + 1) + " title " + GpQuote(t.solvers[sv]);
      profile_md << "| " << t.solvers[sv] << " | " << Format(PerformanceProfile(t, sv, 1.0))
                 << " | " << Format(PerformanceProfile(t, sv, kInf)) << " |";
      for (double fraction : kAnytimeFractions) {
        profile_md << " " << Format(DataProfile(t, sv, fraction * max_budget)) << " |";
      }
      profile_md << "\n";
    }
    for (const std::string terminal :
         {"pngcairo size 900,560 noenhanced", "svg size 900,560 noenhanced"}) {
      const std::string ext = terminal.rfind("png", 0) == 0 ? "png" : "svg";
      gp << "set terminal " << terminal << "\n"
         << "set output '" << stem << "-performance." << ext << "'\n"
         << "set title "
         << GpQuote(std::string("Performance profile (Dolan-More), tolerance ") + tol + ", " +
                    std::to_string(t.problems.size()) + " problems")
         << "\n"
         << "set xlabel 'tau: evaluations / fewest evaluations of any solver (log2)'\n"
         << "set ylabel 'fraction of problems solved'\nset logscale x 2\nset yrange [0:1.05]\n"
         << "set xrange [1:" << max_ratio << "]\n"
         << "plot " << performance_plot << "\nunset logscale x\n"
         << "set output '" << stem << "-data." << ext << "'\n"
         << "set title "
         << GpQuote(std::string("Data profile (More-Wild), tolerance ") + tol + ", " +
                    std::to_string(t.problems.size()) + " problems")
         << "\n"
         << "set xlabel 'objective evaluations'\nset xrange [0:" << max_budget << "]\n"
         << "plot " << data_plot << "\nset autoscale x\nset autoscale y\nunset output\n";
    }
    figures.push_back(
        {stem + "-performance", std::string("Performance profile, tolerance ") + tol});
    figures.push_back({stem + "-data", std::string("Data profile, tolerance ") + tol});
  }
  WriteFileAtomically((std::filesystem::path(folder) / "study.gp").string(), gp.str());
  const std::string warning = RunGnuplot(folder, "study.gp");
  if (!records.empty()) {
    md << "\n## Performance and data profiles\n\n"
          "A problem is a (case, integrator, seed index); a run solves it once its best-so-far J "
          "passes J <= f_L + tolerance (f_0 - f_L) (More and Wild 2009), f_0 the median first "
          "best-so-far J of the case's runs, f_L the case's open-loop bound (J minimised over the "
          "wheel speeds themselves: no controller scores lower), or the lowest J any run found "
          "where the bound was not computed. Performance profile (Dolan and More 2002): the "
          "fraction of problems a solver "
          "solves within a factor tau of the fewest evaluations any solver needed; data "
          "profile: the fraction solved within a number of evaluations.\n"
       << profile_md.str();
  }
  md << "\n## Figures\n\n";
  if (!warning.empty()) md << "> " << warning << "\n\n";
  for (const auto& [stem, caption] : figures) {
    md << "![" << caption << "](" << stem << ".png)\n\n"
       << caption << " ([SVG](" << stem << ".svg))\n\n";
  }
  const std::string report = (std::filesystem::path(folder) / "report.md").string();
  WriteFileAtomically(report, md.str());
  return report;
}

}  // namespace kinetune::toolbox
