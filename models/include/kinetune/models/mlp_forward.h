#pragma once
// The network's forward pass (eq. 23-26) for doubles: the rollout's hot path. The weights are
// first rearranged once per rollout (Prepare) into a layout whose loops vectorise without
// remainders: V transposed, and every per-node array padded with zeros to a multiple of 4
// nodes. The pass is compiled for the baseline instruction set and, on x86-64, for AVX2,
// picked at run time; both compute the same bits.

#include "kinetune/models/mlp_structure.h"

namespace kinetune::models {

/// Hidden nodes in the prepared layout: `hidden` padded with zero-weight nodes to a multiple
/// of 4 (the batched rollout reads the same layout, batch_rollout.cc).
inline constexpr int MlpPaddedHidden(int hidden) { return (hidden + 3) / 4 * 4; }

/// Doubles PrepareMlpWorkspace writes for `inputs` inputs and `hidden` nodes.
int MlpWorkspaceSize(int inputs, int hidden);

/// Flat weights in the preset's layout -> the forward pass's layout.
void PrepareMlpWorkspace(const double* weights, int inputs, int hidden, double* workspace);

/// outputs[0..1] = W F(V x - B1) - B2, read from the prepared workspace. Every node sums its
/// products in input order; each output sums four interleaved partial sums, in a fixed order.
void MlpForward(const double* workspace, const double* x, int inputs, int hidden,
                Activation activation, double* outputs);

}  // namespace kinetune::models
