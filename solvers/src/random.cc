#include "kinetune/solvers/random.h"

namespace kinetune::solvers {

void Rng::Seed(result_type seed) {
  state_[0] = seed;
  for (int i = 1; i < kN; ++i) {
    state_[i] = 6364136223846793005ULL * (state_[i - 1] ^ (state_[i - 1] >> 62)) +
                static_cast<result_type>(i);
  }
  next_ = kN;
}

void Rng::Regenerate() {
  constexpr result_type kMatrix = 0xB5026F5AA96619E9ULL;
  constexpr result_type kUpper = 0xFFFFFFFF80000000ULL;  // the top 33 bits
  constexpr result_type kLower = 0x7FFFFFFFULL;          // the low 31 bits
  // The twist of word i from its top bits and the next word's low bits; the matrix is added
  // when the lowest bit is set, selected by a mask rather than a branch.
  const auto twist = [&](result_type a, result_type b) {
    const result_type y = (a & kUpper) | (b & kLower);
    return (y >> 1) ^ (kMatrix & (0 - (y & 1)));
  };
  for (int i = 0; i < kN - kM; ++i) state_[i] = state_[i + kM] ^ twist(state_[i], state_[i + 1]);
  for (int i = kN - kM; i < kN - 1; ++i) {
    state_[i] = state_[i + kM - kN] ^ twist(state_[i], state_[i + 1]);
  }
  state_[kN - 1] = state_[kM - 1] ^ twist(state_[kN - 1], state_[0]);
  next_ = 0;
}

}  // namespace kinetune::solvers
