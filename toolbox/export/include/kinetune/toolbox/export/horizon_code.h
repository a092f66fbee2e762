#pragma once
// The receding horizon as exported code: for a case whose controller runs under a
// receding horizon (models/receding_horizon.h), `kinetune export` writes beside the controller
// kt_horizon.h and kt_horizon.c (C) or kt_horizon.hpp (C++): the bounded Levenberg-Marquardt
// over the next h wheel commands, with the exact forward sensitivities of the Euler model, its
// two starts (the controller's own rollout, the previous solution shifted) and the controller
// as its fallback. Operation for operation models/src/receding_horizon.cc and
// models/closed_loop.h's RecedingHorizonCommand, its linear solve models/cholesky_solve.h's, so
// that in double precision it gives the toolbox's commands bit for bit. The interface:
//
//   void kt_horizon_reset(kt_horizon_state *s);
//   void kt_horizon_step(kt_horizon_state *s, double x, double y, double theta,
//                        const kt_reference_sample *now, const kt_reference_sample *next,
//                        int count, int max_iterations, double *vr, double *vl,
//                        kt_horizon_result *result);
//
// Fixed capacity KT_HORIZON_STEPS (the case's steps), nothing allocated, no static state: the
// optimiser's memory and working arrays are in the caller's kt_horizon_state.

#include <vector>

#include "kinetune/toolbox/export/code_dialect.h"
#include "kinetune/toolbox/export/control_law_code.h"
#include "kinetune/toolbox/export/controller_files.h"
#include "kinetune/toolbox/export/export_source.h"

namespace kinetune::toolbox {

/// The horizon's files for the controller `law` of `source` (whose case has a receding
/// horizon): kt_horizon.h and kt_horizon.c, or kt_horizon.hpp.
std::vector<ExportedFile> HorizonFiles(const ExportSource& source, const ControlLawCode& law,
                                       const CodeDialect& dialect);

}  // namespace kinetune::toolbox
