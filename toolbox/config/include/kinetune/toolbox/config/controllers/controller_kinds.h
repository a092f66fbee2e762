#pragma once
// The registry of controller kinds, shaped like the integrator registry: a case's
// "controller.type" names one. Each kind is a config struct of its own (controllers/*_kind.h)
// that reads and writes its JSON fields, builds its models::Controller for any scalar, and
// says its wheel-speed limit and preview; the exporter finds its C code by overload
// (toolbox/export/control_law_code.h). Adding a kind is its header, its source and one entry
// in ControllerKind below; no other file names a kind.

#include <optional>
#include <string>
#include <string_view>
#include <variant>
#include <vector>

#include "kinetune/toolbox/config/controllers/kanayama_kind.h"
#include "kinetune/toolbox/config/controllers/kanayama_residual_kind.h"
#include "kinetune/toolbox/config/controllers/linear_kind.h"
#include "kinetune/toolbox/config/controllers/mlp_kind.h"

namespace kinetune::toolbox {

/// Every kind, in the order errors list them; the first is the default (the paper's).
using ControllerKind = std::variant<MlpKind, LinearKind, KanayamaKind, KanayamaResidualKind>;

/// The kinds' names, in ControllerKind's order.
std::vector<std::string> ControllerKindNames();
/// "mlp, linear, kanayama": the names as errors list them.
std::string ControllerKindList();
/// The kind called `name`, with its defaults; nullopt when no kind has that name.
std::optional<ControllerKind> FindControllerKind(std::string_view name);
/// As FindControllerKind; throws ConfigError naming `field` and the valid names instead.
ControllerKind ControllerKindNamed(std::string_view name,
                                   const std::string& field = "controller.type");
/// The name of the kind `kind` holds.
std::string_view NameOf(const ControllerKind& kind);

}  // namespace kinetune::toolbox
