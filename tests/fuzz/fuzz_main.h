#pragma once
// The libFuzzer entry point around a Check...Input function: a ContractViolation is printed
// and aborts, which libFuzzer records as a crash (the input is saved as an artifact).

#include <cstdio>
#include <cstdlib>

#include "fuzz_contract.h"

#define KINETUNE_FUZZ_TARGET(check)                                                \
  extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) { \
    try {                                                                          \
      check(data, size);                                                           \
    } catch (const kinetune::fuzz::ContractViolation& e) {                         \
      std::fprintf(stderr, "fuzz: contract violated: %s\n", e.what());             \
      std::abort();                                                                \
    }                                                                              \
    return 0;                                                                      \
  }
