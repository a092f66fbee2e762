// The solvers' engine against the standard's: the same numbers, so that a seed keeps giving
// the runs it gave when the engine was std::mt19937_64.

#include <cstdint>
#include <random>

#include <gtest/gtest.h>

#include "kinetune/solvers/random.h"

namespace kinetune::solvers {
namespace {

TEST(Rng, GivesTheStandardMersenneTwistersSequence) {
  for (std::uint64_t seed : {0ULL, 1ULL, 5489ULL, 0x9e3779b97f4a7c15ULL, ~0ULL}) {
    std::mt19937_64 standard(seed);
    Rng ours(seed);
    // Several regenerations of the 312-word state.
    for (int i = 0; i < 100000; ++i)
      ASSERT_EQ(ours(), standard()) << "seed " << seed << ", number " << i;
  }
}

TEST(Rng, TheStandardsTenThousandthNumber) {
  // [rand.predef]: the 10000th consecutive invocation of a default-constructed mt19937_64.
  Rng rng;
  Rng::result_type value = 0;
  for (int i = 0; i < 10000; ++i) value = rng();
  EXPECT_EQ(value, 9981545732273789042ULL);
}

TEST(Rng, ACopyContinuesTheSameSequence) {
  Rng a(42);
  for (int i = 0; i < 500; ++i) a();
  Rng b = a;
  EXPECT_EQ(a, b);
  for (int i = 0; i < 1000; ++i) ASSERT_EQ(a(), b());
  b();
  EXPECT_FALSE(a == b);
}

TEST(Rng, MeetsTheUniformRandomBitGeneratorConcept) {
  static_assert(std::uniform_random_bit_generator<Rng>);
  Rng rng(7);
  std::uniform_int_distribution<int> die(1, 6);
  for (int i = 0; i < 100; ++i) {
    const int roll = die(rng);
    EXPECT_GE(roll, 1);
    EXPECT_LE(roll, 6);
  }
}

}  // namespace
}  // namespace kinetune::solvers
