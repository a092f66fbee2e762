// Kanayama's tracking law as exported code, in the order of models/kanayama_controller.h.

#include "kinetune/toolbox/export/control_law_code.h"

namespace kinetune::toolbox {

ControlLawCode LawCode(const KanayamaKind& /*kind*/, const models::DiffDriveParams& robot,
                       std::span<const double> gains, const CodeDialect& dialect) {
  using models::ControllerSignal;
  ControlLawCode law;
  law.description = {
      "kanayama, Kanayama's tracking law (Kanayama, Kimura, Miyazaki, Noguchi, ICRA 1990):",
      "V = v_ref cos(eth) + kx ex,  Omega = w_ref + v_ref (ky ey + kth sin(eth))"};
  const CodeDialect::Values values = {
      {"kx", dialect.Real(gains[0])},
      {"ky", dialect.Real(gains[1])},
      {"kth", dialect.Real(gains[2])},
      {"ex", SignalExpression(ControllerSignal::kErrorX, dialect)},
      {"ey", SignalExpression(ControllerSignal::kErrorY, dialect)},
      {"eth", SignalExpression(ControllerSignal::kErrorTheta, dialect)},
      {"v_ref", SignalExpression(ControllerSignal::kReferenceSpeed, dialect)},
      {"w_ref", SignalExpression(ControllerSignal::kReferenceTurnRate, dialect)}};
  law.definitions = dialect.Fill(R"(/* Kanayama's gains. */
@constant@ kt_real kt_kx = @kx@;
@constant@ kt_real kt_ky = @ky@;
@constant@ kt_real kt_kth = @kth@;
)",
                                 values);
  for (ControllerSignal s :
       {ControllerSignal::kErrorX, ControllerSignal::kErrorY, ControllerSignal::kErrorTheta,
        ControllerSignal::kReferenceSpeed, ControllerSignal::kReferenceTurnRate}) {
    law.reads[static_cast<int>(s)] = true;
  }
  law.body = dialect.Fill(R"(  /* Kanayama's law: the twist (V, Omega). */
  const kt_real out0 = @v_ref@ * @cos@(@eth@) + kt_kx * @ex@;
  const kt_real out1 = @w_ref@ + @v_ref@ * (kt_ky * @ey@ + kt_kth * @sin@(@eth@));
)",
                          values);
  law.body += OutputStageCode(models::ControllerOutput::kTwist, robot, 0.0, dialect, &law);
  return law;
}

}  // namespace kinetune::toolbox
