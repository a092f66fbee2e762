#pragma once
// One controller's law as exported code: the statements kt_controller_step runs between
// reading the robot-frame error and writing the wheel speeds, and the named constants they
// read. Each law follows its model's operation order (models/mlp_forward.cc,
// models/linear_controller.h, models/kanayama_controller.h, models/output_stage.h) so that the
// double-precision export rounds as the toolbox's rollout does.
//
// The statements see the step's parameters ex, ey, eth, v_ref, w_ref (double) and the state s
// (s->ex_prev, ... of kt_real), and must leave the wheel speeds in `right` and `left`
// (kt_real, declared by the step).

#include <span>
#include <string>
#include <vector>

#include "kinetune/models/controller.h"
#include "kinetune/models/diff_drive.h"
#include "kinetune/toolbox/config/case_config.h"
#include "kinetune/toolbox/export/code_dialect.h"

namespace kinetune::toolbox {

struct ControlLawCode {
  std::vector<std::string> description;  ///< lines of the file's header comment
  std::string definitions;               ///< file-scope constants (named weight arrays) and helpers
  /// Standard headers the definitions need beyond <math.h> (C) or <cmath> (C++).
  std::vector<std::string> headers;
  std::string body;  ///< the step's statements, indented two spaces
  /// Which of ControllerSignal the law reads: the step keeps the previous error and wheel
  /// speeds in its state only when they are read, and marks unread parameters unused.
  bool reads[models::kNumControllerSignals] = {};
};

// The law of each controller kind (controllers/controller_kinds.h), one overload per kind in
// its own <kind>_law_code.cc; LawCodeFor finds it from the case's kind.

/// The paper's network (eq. 23-26) with any inputs, hidden size, activation, output mode and
/// saturation; `weights` in the preset layout (V, B1, W, B2).
ControlLawCode LawCode(const MlpKind& structure, const models::DiffDriveParams& robot,
                       std::span<const double> weights, const CodeDialect& dialect);
/// K s + b over the configured inputs, then the output mode and saturation; `weights` are K
/// row-major, then b.
ControlLawCode LawCode(const LinearKind& structure, const models::DiffDriveParams& robot,
                       std::span<const double> weights, const CodeDialect& dialect);
/// Kanayama's law; `gains` are (kx, ky, kth).
ControlLawCode LawCode(const KanayamaKind& kind, const models::DiffDriveParams& robot,
                       std::span<const double> gains, const CodeDialect& dialect);
/// Kanayama's law plus a network's correction; `parameters` are the gains, then the weights.
ControlLawCode LawCode(const KanayamaResidualKind& kind, const models::DiffDriveParams& robot,
                       std::span<const double> parameters, const CodeDialect& dialect);

/// The law of the case's controller (its "type"), with `parameters` of the right count.
ControlLawCode LawCodeFor(const CaseConfig& config, std::span<const double> parameters,
                          const CodeDialect& dialect);

/// models/tracking_error.h's WrapAngle as a C function `name`, in its order, before Fill (it
/// reads @helper@, @pi@, @two_pi@, @isfinite@ and @ceil@): the exported tracking error and the
/// exported horizon's cost wrap their headings with it.
std::string WrapAngleCode(const std::string& name);

// ---- parts shared by the configurable laws (the MLP, the linear law) ----

/// The expression of one signal inside the step: "ex", "s->vr_prev", "(kt_real)v_ref", ...
std::string SignalExpression(models::ControllerSignal signal, const CodeDialect& dialect);

/// "const kt_real in[KT_NUM_INPUTS] = {...};", one commented line per input in the configured
/// order; marks the signals read in `law`.
std::string InputVectorCode(const std::vector<models::ControllerSignal>& inputs,
                            const CodeDialect& dialect, ControlLawCode* law);

/// From the raw outputs out0, out1 (kt_real) to `right`, `left`: the wheel speeds as they are,
/// or a twist (V, Omega) or a correction to the reference's twist, turned into wheel speeds,
/// then the optional saturation. Marks the reference twist read in `law` when it is.
std::string OutputStageCode(models::ControllerOutput output, const models::DiffDriveParams& robot,
                            double limit_mps, const CodeDialect& dialect, ControlLawCode* law);
/// The description lines of the configurable laws' common settings.
std::string InputsDescription(const std::vector<models::ControllerSignal>& inputs);
std::string OutputDescription(models::ControllerOutput output, double limit_mps);

}  // namespace kinetune::toolbox
