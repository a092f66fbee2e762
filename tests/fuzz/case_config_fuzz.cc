// libFuzzer entry point; the promises checked are in case_config_check.h.
#include "fuzz_main.h"
#include "case_config_check.h"

KINETUNE_FUZZ_TARGET(kinetune::fuzz::CheckCaseConfigInput)
