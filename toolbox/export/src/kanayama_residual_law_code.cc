// Kanayama's law with a network's correction as exported code, in the order of
// models/residual_controller.h: the law's wheel speeds, the network's, their sum, then the
// saturation. Each part's statements run in a block of their own, so that their names
// (out0, out1, in, ...) do not meet.

#include <algorithm>

#include "kinetune/toolbox/export/control_law_code.h"

namespace kinetune::toolbox {

namespace {

// Statements one block deeper: two more spaces on every line that has any.
std::string Indented(const std::string& body) {
  std::string out;
  bool line_start = true;
  for (char c : body) {
    if (line_start && c != '\n') out += "  ";
    out += c;
    line_start = c == '\n';
  }
  return out;
}

}  // namespace

ControlLawCode LawCode(const KanayamaResidualKind& kind, const models::DiffDriveParams& robot,
                       std::span<const double> parameters, const CodeDialect& dialect) {
  const std::size_t gains = 3;
  const ControlLawCode law = LawCode(kind.law, robot, parameters.first(gains), dialect);
  const ControlLawCode network = LawCode(kind.network, robot, parameters.subspan(gains), dialect);
  ControlLawCode out;
  out.description = {"kanayama_residual: Kanayama's law plus a network's correction of its "
                     "wheel speeds, then the saturation of the sum"};
  for (const auto* part : {&law, &network}) {
    for (const std::string& line : part->description) out.description.push_back("  " + line);
    for (const std::string& h : part->headers) {
      if (std::find(out.headers.begin(), out.headers.end(), h) == out.headers.end()) {
        out.headers.push_back(h);
      }
    }
    for (int i = 0; i < models::kNumControllerSignals; ++i) {
      out.reads[i] = out.reads[i] || part->reads[i];
    }
  }
  out.definitions = law.definitions + "\n" + network.definitions;
  out.body = "  kt_real law_right, law_left;\n  {\n" + Indented(law.body) +
             "    law_right = right;\n    law_left = left;\n  }\n  {\n" +
             Indented(network.body) +
             "  }\n  /* The law's wheel speeds plus the network's correction. */\n"
             "  {\n    const kt_real out0 = law_right + right;\n"
             "    const kt_real out1 = law_left + left;\n" +
             Indented(OutputStageCode(models::ControllerOutput::kWheelSpeeds, robot,
                                      kind.wheel_speed_limit_mps, dialect, &out)) +
             "  }\n";
  return out;
}

}  // namespace kinetune::toolbox
