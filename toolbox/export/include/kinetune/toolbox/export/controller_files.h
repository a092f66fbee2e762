#pragma once
// The files of an exported controller: for C, kt_controller.h (the interface, the state struct
// and the robot's constants) and kt_controller.c (the weights as named constant arrays and the
// functions); for C++, kt_controller.hpp (the same in namespace kt, inline, and a class
// kt::Controller around it). Each starts with a comment block saying where the controller came
// from. The interface:
//
//   void kt_controller_reset(kt_controller_state *s);
//   void kt_controller_step(kt_controller_state *s, double ex, double ey, double eth,
//                           double v_ref, double w_ref, double *vr, double *vl);
//   void kt_tracking_error(double x_ref, double y_ref, double theta_ref,
//                          double x, double y, double theta,
//                          double *ex, double *ey, double *eth);
//
// No dependency beyond <math.h> (<cmath>), nothing allocated: the state is a struct.

#include <string>
#include <vector>

#include "kinetune/toolbox/export/export_options.h"
#include "kinetune/toolbox/export/export_source.h"

namespace kinetune::toolbox {

struct ExportedFile {
  std::string name;  ///< e.g. "kt_controller.h"
  std::string text;
};

/// The files for `options`. ConfigError when a parameter does not fit the precision (a float
/// export of a weight beyond float's range).
std::vector<ExportedFile> ControllerFiles(const ExportSource& source, const ExportOptions& options);

}  // namespace kinetune::toolbox
