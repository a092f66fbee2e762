// libFuzzer entry point; the promises checked are in design_config_check.h.
#include "fuzz_main.h"
#include "design_config_check.h"

KINETUNE_FUZZ_TARGET(kinetune::fuzz::CheckDesignConfigInput)
