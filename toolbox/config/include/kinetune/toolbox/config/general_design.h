#pragma once
// The design the toolbox recommends for a controller to put on a robot, `kinetune design
// general`: one network for any smooth path, not one path. How each choice was made is in
// validation/results/generalisation.md and validation/results/general_structure.md.

#include "kinetune/toolbox/config/design_config.h"

namespace kinetune::toolbox {

/// The built-in design "general": a training suite of 48 generated paths (circles both ways,
/// figure-eights, weaves, lane changes, smooth random curves, straights; 0.025-0.22 m/s, turns
/// up to 1.05 rad/s, starts up to 0.75 m and 1.2 rad off the path: a margin around the ranges
/// it is meant for, 0.03-0.2 m/s, 1 rad/s, 0.4 m and 0.5 rad), each weighted by 1 / the J of
/// Kanayama's law tuned on it, a validation suite of 20 from another seed; the robot at 10 Hz on
/// the exact arc, its wheels limited to 0.5 m/s behind servos with a 50 ms lag; the network
/// with feedforward (it corrects the reference's own twist) over the errors, their previous
/// values and the reference's twist now and 0.5 s ahead; CFA-ABC then Ceres.
DesignConfig GeneralDesign();

/// "general-2hz": the recipe before it designed at the robot's rate (the paper's Euler step at
/// 2 Hz, an ideal servo, a receding horizon over the network); kept for the studies that
/// measured it.
DesignConfig GeneralTwoHertzDesign();

}  // namespace kinetune::toolbox
