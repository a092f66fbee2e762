// libFuzzer entry point; the promises checked are in study_config_check.h.
#include "fuzz_main.h"
#include "study_config_check.h"

KINETUNE_FUZZ_TARGET(kinetune::fuzz::CheckStudyConfigInput)
