// libFuzzer entry point; the promises checked are in csv_trajectory_check.h.
#include "fuzz_main.h"
#include "csv_trajectory_check.h"

KINETUNE_FUZZ_TARGET(kinetune::fuzz::CheckCsvTrajectoryInput)
