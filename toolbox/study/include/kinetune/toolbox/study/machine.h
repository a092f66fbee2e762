#pragma once
// The machine a study runs on, for results that depend on it (runs under a wall-time budget:
// equal-time comparisons are comparisons on one machine).

#include <string>

namespace kinetune::toolbox {

/// "CPU model, N logical cores, OS release machine" (from /proc/cpuinfo and uname; parts that
/// cannot be read are left out).
std::string MachineDescription();

}  // namespace kinetune::toolbox
