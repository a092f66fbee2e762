#pragma once
// The design the toolbox recommends for a controller to put on a robot, `kinetune design
// general`: one network for any smooth path, not one path. How each choice was made is in
// validation/results/generalisation.md and validation/results/general_structure.md.

#include "kinetune/toolbox/config/design_config.h"

namespace kinetune::toolbox {

/// The built-in design "general": a training suite of 32 generated paths (circles both ways,
/// figure-eights, weaves, lane changes, smooth random curves, straights; 0.025-0.22 m/s, turns
/// up to 1.05 rad/s, starts up to 0.75 m and 1.2 rad off the path: a margin around the ranges
/// it is meant for, 0.03-0.2 m/s, 1 rad/s, 0.5 m and 1 rad), a validation suite of 20 from
/// another seed, the network with feedforward (it corrects the reference's own twist), the
/// robot's wheels limited to 0.5 m/s, a wheel-speed-rate weight in the objective, and
/// CFA-ABC then Ceres.
DesignConfig GeneralDesign();

}  // namespace kinetune::toolbox
