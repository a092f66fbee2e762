// The solver conformance suite (tests/solvers/conformance_test.cc), run for the pagmo solvers:
// the same source, with the pagmo traits as its type list.

#include <type_traits>

#include "kinetune/solvers/pagmo_solvers.h"

#define KINETUNE_CONFORMANCE_TYPES "pagmo_conformance_types.h"
#include "conformance_test.cc"
