#include "kinetune/toolbox/export/control_law_code.h"

#include <algorithm>

#include "kinetune/toolbox/io/config_error.h"

namespace kinetune::toolbox {

namespace {

using models::ControllerSignal;

// Per signal, in ControllerSignal's order: its expression inside the step (a double parameter
// of kt_controller_step, or a field of the state) and what it is.
struct SignalText {
  const char* expression;
  bool parameter;
  const char* meaning;
};
constexpr SignalText kSignals[models::kNumControllerSignals] = {
    {"ex", true, "error along the robot's heading (m)"},
    {"ey", true, "error across the robot's heading (m)"},
    {"eth", true, "heading error (rad)"},
    {"s->ex_prev", false, "ex of the previous step (m)"},
    {"s->ey_prev", false, "ey of the previous step (m)"},
    {"s->eth_prev", false, "eth of the previous step (rad)"},
    {"s->vr_prev", false, "right wheel speed of the previous step (m/s)"},
    {"s->vl_prev", false, "left wheel speed of the previous step (m/s)"},
    {"ex_ahead", true, "ex to the reference sample the preview's periods later (m)"},
    {"ey_ahead", true, "ey to the reference sample the preview's periods later (m)"},
    {"eth_ahead", true, "eth to the reference sample the preview's periods later (rad)"},
    {"v_ref", true, "the reference's linear speed (m/s)"},
    {"w_ref", true, "the reference's angular speed (rad/s)"},
    {"v_ref_ahead", true, "v_ref of the reference sample the preview's periods later (m/s)"},
    {"w_ref_ahead", true, "w_ref of the reference sample the preview's periods later (rad/s)"}};

const SignalText& TextOf(ControllerSignal signal) { return kSignals[static_cast<int>(signal)]; }

}  // namespace

ControlLawCode LawCodeFor(const CaseConfig& config, std::span<const double> parameters,
                          const CodeDialect& dialect) {
  return std::visit(
      [&](const auto& kind) { return LawCode(kind, config.robot, parameters, dialect); },
      config.controller.kind);
}

std::string WrapAngleCode(const std::string& name) {
  return R"(/* An angle wrapped to (-pi, pi]; one already inside is returned as it is. */
@helper@kt_real )" +
         name + R"((kt_real angle) {
  const kt_real pi = @pi@;
  const kt_real two_pi = @two_pi@;
  kt_real wrapped;
  if ((angle > -pi && angle <= pi) || !@isfinite@(angle)) {
    return angle;
  }
  wrapped = angle - two_pi * @ceil@((angle - pi) / two_pi);
  /* Rounding above may land a hair outside the interval; one turn fixes it. */
  if (wrapped > pi) {
    wrapped -= two_pi;
  }
  if (wrapped <= -pi) {
    wrapped += two_pi;
  }
  return wrapped;
}
)";
}

std::string SignalExpression(ControllerSignal signal, const CodeDialect& dialect) {
  const SignalText& text = TextOf(signal);
  return text.parameter ? dialect.FromDouble(text.expression) : text.expression;
}

std::string InputVectorCode(const std::vector<ControllerSignal>& inputs, const CodeDialect& dialect,
                            ControlLawCode* law) {
  std::string out =
      "  /* The inputs, in the configured order. */\n"
      "  const kt_real in[KT_NUM_INPUTS] = {\n";
  for (std::size_t i = 0; i < inputs.size(); ++i) {
    law->reads[static_cast<int>(inputs[i])] = true;
    std::string item =
        "      " + SignalExpression(inputs[i], dialect) + (i + 1 < inputs.size() ? "," : "");
    item.resize(std::max<std::size_t>(item.size() + 1, 26), ' ');
    out += item + "/* in[" + std::to_string(i) + "] " + models::ToString(inputs[i]) + ": " +
           TextOf(inputs[i]).meaning + " */\n";
  }
  return out + "  };\n";
}

std::string OutputStageCode(models::ControllerOutput output, const models::DiffDriveParams& robot,
                            double limit_mps, const CodeDialect& dialect, ControlLawCode* law) {
  // (out0, out1) as wheel speeds, or as a twist (diff_drive.h's ToWheelSpeeds).
  constexpr const char* kTwist =
      R"(  /* (out0, out1) is the twist (V, Omega); the wheel speeds are V +- Omega L / 2. */
  right = out0 + out1 * @half_axle@;
  left = out0 - out1 * @half_axle@;
)";
  constexpr const char* kWheels = R"(  /* (out0, out1) are the wheel speeds (VR, VL). */
  right = out0;
  left = out1;
)";
  // output_stage.h: V = v_ref + out0 and Omega = w_ref + out1 first, then the wheels.
  constexpr const char* kFeedforwardTwist =
      R"(  /* (out0, out1) corrects the reference's twist: V = v_ref + out0, Omega = w_ref + out1;
     the wheel speeds are V +- Omega L / 2. */
  right = (@v_ref@ + out0) + (@w_ref@ + out1) * @half_axle@;
  left = (@v_ref@ + out0) - (@w_ref@ + out1) * @half_axle@;
)";
  const std::string half_axle = dialect.Real(0.5 * robot.axle_length_m);
  std::string out = kWheels;
  if (output == models::ControllerOutput::kTwist) {
    out = dialect.Fill(kTwist, {{"half_axle", half_axle}});
  } else if (output == models::ControllerOutput::kFeedforwardTwist) {
    law->reads[static_cast<int>(ControllerSignal::kReferenceSpeed)] = true;
    law->reads[static_cast<int>(ControllerSignal::kReferenceTurnRate)] = true;
    out =
        dialect.Fill(kFeedforwardTwist,
                     {{"half_axle", half_axle},
                      {"v_ref", SignalExpression(ControllerSignal::kReferenceSpeed, dialect)},
                      {"w_ref", SignalExpression(ControllerSignal::kReferenceTurnRate, dialect)}});
  }
  if (limit_mps > 0) {
    out += dialect.Fill(R"(  /* Saturation: |VR|, |VL| <= @limit@ m/s. */
  if (right > @limit@) {
    right = @limit@;
  } else if (right < -@limit@) {
    right = -@limit@;
  }
  if (left > @limit@) {
    left = @limit@;
  } else if (left < -@limit@) {
    left = -@limit@;
  }
)",
                        {{"limit", dialect.Real(limit_mps)}});
  }
  return out;
}

std::string InputsDescription(const std::vector<ControllerSignal>& inputs) {
  std::string out = "inputs (" + std::to_string(inputs.size()) + "):";
  for (std::size_t i = 0; i < inputs.size(); ++i) {
    out += (i == 0 ? " " : ", ") + models::ToString(inputs[i]);
  }
  return out;
}

std::string OutputDescription(models::ControllerOutput output, double limit_mps) {
  const std::string out =
      output == models::ControllerOutput::kTwist
          ? "outputs: the twist (V, Omega), turned into wheel speeds"
      : output == models::ControllerOutput::kFeedforwardTwist
          ? "outputs: a correction to the reference's twist (v_ref + out0, w_ref + out1), turned "
            "into wheel speeds"
          : "outputs: the wheel speeds (VR, VL)";
  if (limit_mps <= 0) return out + "; no saturation";
  return out + "; wheel speeds saturated at +-" + ShortestDecimal(limit_mps) + " m/s";
}

}  // namespace kinetune::toolbox
