// The linear state-feedback law as exported code, in the order of models/linear_controller.h.

#include "kinetune/toolbox/export/control_law_code.h"

namespace kinetune::toolbox {

ControlLawCode LawCode(const LinearKind& structure, const models::DiffDriveParams& robot,
                       std::span<const double> weights, const CodeDialect& dialect) {
  const int m = structure.NumInputs();
  ControlLawCode law;
  law.description = {"linear, the state-feedback law (out0, out1) = K in + b over " +
                         std::to_string(m) + " inputs",
                     InputsDescription(structure.inputs),
                     OutputDescription(structure.output, structure.wheel_speed_limit_mps)};
  law.definitions =
      "/* The linear law: (out0, out1) = K in + b. */\n"
      "enum { KT_NUM_INPUTS = " +
      std::to_string(m) + " };\n\n" +
      dialect.Array("K: the gains; row o is output o, column i is input in[i].", "kt_K",
                    {"2", "KT_NUM_INPUTS"}, weights.data(), 2, m, "output") +
      "\n" +
      dialect.Array("b: the outputs' offsets (added).", "kt_b", {"2"}, weights.data() + 2 * m, 0,
                    2);
  law.body = InputVectorCode(structure.inputs, dialect, &law);
  law.body += R"(  kt_real out0 = kt_K[0][0] * in[0];
  kt_real out1 = kt_K[1][0] * in[0];
  int i;
  /* Each output sums its products in input order, then adds its offset. */
  for (i = 1; i < KT_NUM_INPUTS; ++i) {
    out0 += kt_K[0][i] * in[i];
    out1 += kt_K[1][i] * in[i];
  }
  out0 += kt_b[0];
  out1 += kt_b[1];
)";
  law.body += OutputStageCode(structure.output, robot, structure.wheel_speed_limit_mps, dialect,
                              &law);
  return law;
}

}  // namespace kinetune::toolbox
