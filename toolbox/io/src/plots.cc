#include "kinetune/toolbox/io/plots.h"

#include <fcntl.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "kinetune/toolbox/io/atomic_file.h"
#include "kinetune/toolbox/io/version.h"

namespace kinetune::toolbox {

namespace {

// gnuplot string literal in single quotes: only the quote itself needs doubling.
std::string Quote(const std::string& s) {
  std::string out = "'";
  for (char c : s) out += c == '\'' ? std::string("''") : std::string(1, c);
  return out + "'";
}

std::string Number(double v) {
  char buffer[32];
  std::snprintf(buffer, sizeof buffer, "%.6g", v);
  return buffer;
}

void AddFigure(std::ostringstream& gp, const std::string& file, const std::string& title,
               std::vector<std::string>* files, std::vector<std::string>* titles) {
  gp << "\nset output " << Quote(file) << "\n";
  files->push_back(file);
  titles->push_back(title);
}

}  // namespace

std::string PlotScript(const PlotRequest& request, std::vector<std::string>* files,
                       std::vector<std::string>* titles) {
  std::ostringstream gp;
  gp << "# Figures of a kinetune " << kinetune::kVersion << " design; run in this folder:\n"
     << "#   gnuplot " << request.script_name << "\n"
     << "set datafile separator comma\n"
     // pngcairo draws anti-aliased lines; the libgd png terminal is the fallback.
     << "if (strstrt(GPVAL_TERMINALS, 'pngcairo') > 0) {\n"
     << "  set terminal pngcairo size 960,640 noenhanced font 'Sans,11' linewidth 1.5\n"
     << "} else {\n"
     << "  set terminal png size 960,640 noenhanced\n"
     << "}\n"
     // Labels are names, shown as written: a case called paper_circle keeps its underscore
     // (enhanced text would read it as a subscript). Greek letters are UTF-8.
     << "set encoding utf8\n"
     << "set grid\nset key box opaque\n";
  for (const PlotCase& c : request.cases) {
    const std::string f = Quote(c.series_csv);
    const std::string p = c.file_prefix;
    // The CSV's columns (toolbox::ToCsv): 2 t, 3-5 pose, 6-8 reference, 9-11 global error,
    // 15-16 wheel speeds, 17-18 wheel angular speeds, 19 V, 20 Omega, 21-22 the reference's
    // twist. Controls are held over a sample (zero-order hold), hence "steps".
    AddFigure(gp, p + "path.png", c.title + ": path vs reference", files, titles);
    gp << "set title " << Quote(c.title + ": robot path vs reference (x-y)") << "\n"
       << "set size ratio -1\nset xlabel 'x (m)'\nset ylabel 'y (m)'\n"
       // The robot first, the dashed reference on top: where they coincide both stay visible.
       << "plot " << f << " skip 1 using 3:4 with lines lw 3 lc rgb '#1f77b4' title 'robot', "
       << "'' skip 1 using 6:7 with lines dt 2 lw 2 lc rgb '#d62728' title 'reference', "
       << "'' skip 1 every ::0::0 using 3:4 with points pt 7 ps 1.5 lc rgb '#1f77b4' "
       << "title 'robot start'\n"
       << "set size noratio\nset autoscale xfix\n";

    AddFigure(gp, p + "pose.png", c.title + ": x(t), y(t), theta(t) vs reference", files,
              titles);
    gp << "set multiplot layout 3,1 title " << Quote(c.title + ": pose vs reference") << "\n"
       << "unset title\nset xlabel ''\n";
    const char* names[3] = {"x (m)", "y (m)", "theta (rad)"};
    for (int i = 0; i < 3; ++i) {
      if (i == 2) gp << "set xlabel 't (s)'\n";
      gp << "set ylabel " << Quote(names[i]) << "\n"
         << "plot " << f << " skip 1 using 2:" << 3 + i
         << " with lines lw 3 lc rgb '#1f77b4' title 'robot', '' skip 1 using 2:" << 6 + i
         << " with lines dt 2 lw 2 lc rgb '#d62728' title 'reference r[k+lead]'\n";
    }
    gp << "unset multiplot\n";

    AddFigure(gp, p + "errors.png", c.title + ": tracking errors (global frame)", files,
              titles);
    gp << "set title " << Quote(c.title + ": tracking errors e = r[k+lead] - q[k]") << "\n"
       << "set xlabel 't (s)'\nset ylabel 'error (m, rad)'\n"
       << "plot " << f << " skip 1 using 2:9 with lines lw 2 title 'e_x (m)', '' skip 1 using "
       << "2:10 with lines lw 2 title 'e_y (m)', '' skip 1 using 2:11 with lines lw 2 title "
       << "'e_θ (rad)', 0 with lines lc rgb 'black' notitle\n";

    AddFigure(gp, p + "wheels.png", c.title + ": wheel speeds", files, titles);
    gp << "set multiplot layout 2,1 title " << Quote(c.title + ": wheel speeds") << "\n"
       << "unset title\nset xlabel ''\nset ylabel 'linear (m/s)'\n"
       << "plot " << f << " skip 1 using 2:15 with steps lw 2 title 'V_R', '' skip 1 using "
       << "2:16 with steps lw 2 title 'V_L'\n"
       << "set xlabel 't (s)'\nset ylabel 'angular (rad/s)'\n"
       << "plot " << f << " skip 1 using 2:17 with steps lw 2 title 'V_R / R_a', '' skip 1 "
       << "using 2:18 with steps lw 2 title 'V_L / R_a'\n"
       << "unset multiplot\n";

    AddFigure(gp, p + "twist.png", c.title + ": linear and angular velocity", files, titles);
    gp << "set multiplot layout 2,1 title "
       << Quote(c.title + ": linear velocity V and angular velocity Omega") << "\n"
       << "unset title\nset xlabel ''\nset ylabel 'V (m/s)'\n"
       << "plot " << f << " skip 1 using 2:19 with steps lw 2 title 'V'\n"
       << "set xlabel 't (s)'\nset ylabel 'Ω (rad/s)'\n"
       << "plot " << f << " skip 1 using 2:20 with steps lw 2 lc rgb '#2ca02c' title "
       << "'Ω'\n"
       << "unset multiplot\n";
  }

  AddFigure(gp, "convergence.png", "best J vs iterations", files, titles);
  gp << "set autoscale x\nset title 'best-so-far J (eq. 38) vs iterations'\n"
     << "set xlabel 'iteration'\nset ylabel 'J'\nset logscale y\n";
  for (int start : request.stage_starts) {
    gp << "set arrow from " << start << ", graph 0 to " << start
       << ", graph 1 nohead dt 3 lc rgb 'gray40'\n";
  }
  gp << "plot " << Quote(request.history_csv)
     << " skip 1 using 1:4 with steps lw 2 lc rgb '#1f77b4' title 'best J'";
  if (request.paper_J > 0) {
    gp << ", " << Number(request.paper_J) << " with lines dt 2 lw 2 lc rgb '#d62728' title "
       << Quote("paper J = " + Number(request.paper_J));
  }
  gp << "\nunset logscale y\nunset arrow\nset output\n";
  return gp.str();
}

PlotResult WritePlots(const PlotRequest& request) {
  std::vector<std::string> files;
  std::vector<std::string> titles;
  const std::string script = PlotScript(request, &files, &titles);
  return RunPlotScript(request.folder, request.script_name, script, files, titles,
                       request.gnuplot);
}

PlotResult RunPlotScript(const std::string& folder_name, const std::string& script_name,
                         const std::string& script, const std::vector<std::string>& files,
                         const std::vector<std::string>& titles, const std::string& gnuplot) {
  PlotResult result;
  const std::filesystem::path folder(folder_name);
  WriteFileAtomically((folder / script_name).string(), script);

  const std::string log = (folder / "gnuplot.log").string();
  const pid_t pid = ::fork();
  if (pid < 0) {
    result.warning = std::string("figures skipped: cannot start gnuplot: ") + std::strerror(errno);
    return result;
  }
  if (pid == 0) {
    // Child: only async-signal-safe calls until exec.
    if (::chdir(folder_name.c_str()) != 0) ::_exit(126);
    const int fd = ::open("gnuplot.log", O_WRONLY | O_CREAT | O_TRUNC, 0644);
    if (fd >= 0) {
      ::dup2(fd, STDOUT_FILENO);
      ::dup2(fd, STDERR_FILENO);
      ::close(fd);
    }
    ::execlp(gnuplot.c_str(), gnuplot.c_str(), script_name.c_str(),
             static_cast<char*>(nullptr));
    ::_exit(127);
  }
  int status = 0;
  while (::waitpid(pid, &status, 0) < 0) {
    if (errno != EINTR) {
      result.warning = std::string("figures skipped: waiting for gnuplot: ") +
                       std::strerror(errno);
      return result;
    }
  }
  if (WIFEXITED(status) && WEXITSTATUS(status) == 127) {
    std::filesystem::remove(log);
    result.warning = "figures skipped: '" + gnuplot +
                     "' was not found in PATH (install gnuplot to get the PNG figures; the "
                     "script " + script_name + " is in the folder)";
    return result;
  }
  std::vector<std::string> missing;
  for (std::size_t i = 0; i < files.size(); ++i) {
    std::error_code ec;
    if (std::filesystem::file_size(folder / files[i], ec) > 0 && !ec) {
      result.files.push_back(files[i]);
      result.titles.push_back(titles[i]);
    } else {
      missing.push_back(files[i]);
    }
  }
  const bool clean = WIFEXITED(status) && WEXITSTATUS(status) == 0;
  if (clean && missing.empty()) {
    // gnuplot's warnings (e.g. empty ranges) are kept only when something went wrong.
    std::filesystem::remove(log);
    return result;
  }
  result.warning = "gnuplot " +
                   (WIFEXITED(status) ? "exited with status " + std::to_string(WEXITSTATUS(status))
                                      : std::string("was killed by a signal")) +
                   "; " + std::to_string(missing.size()) + " of " +
                   std::to_string(files.size()) + " figures missing (see gnuplot.log)";
  return result;
}

}  // namespace kinetune::toolbox
