// libFuzzer entry point; the promises checked are in weights_check.h.
#include "fuzz_main.h"
#include "weights_check.h"

KINETUNE_FUZZ_TARGET(kinetune::fuzz::CheckWeightsInput)
