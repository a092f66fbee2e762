// Built instead of the pagmo tests when kinetune was configured without pagmo: says so.

#include <gtest/gtest.h>

TEST(Pagmo, NotBuilt) {
  GTEST_SKIP() << "kinetune was built without pagmo (KINETUNE_WITH_PAGMO=OFF or libpagmo-dev "
                  "not found): the pagmo_* solvers and their conformance tests are skipped";
}
