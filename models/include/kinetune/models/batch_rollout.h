#pragma once
// Many closed-loop rollouts at once, one per SIMD lane (4 doubles with AVX2, 8 with AVX-512,
// chosen at run time by Google Highway). A single rollout is latency-bound: each step waits
// for the last. Independent rollouts (the candidates of a population, the cases of a suite)
// fill the vector units instead. Every lane performs the operations of ClosedLoop::Run with
// the MLP's prepared forward pass (mlp_forward.cc) in the same order on the same values, so a
// lane's sums are bit-identical to running its loop alone. sin and cos are libm's bits
// (libm_sincos.h: computed in the lanes to within 1/2000 of an ulp, libm called for the lanes
// whose rounding that cannot settle); tanh is libm's, called per lane.
//
// Lanes run together when their loops have the same controller structure and integrator
// (BatchRolloutCompatible); each lane may have its own reference, horizon, initial pose, time
// step, robot and actuators. Loops the kernel does not cover (BatchRolloutSupports) run one by
// one through ClosedLoop::Run, with the same results.

#include <span>
#include <string>

#include "kinetune/models/closed_loop.h"

namespace kinetune::models {

/// What an objective needs of one rollout, summed over k in ClosedLoop order as
/// TrackingObjective sums them: the global errors e[k] and the applied wheel speeds u[k]
/// (u[-1] = 0).
struct RolloutSums {
  double error_sq = 0;       ///< sum ex^2 + ey^2 + eth^2
  double wheel_sq = 0;       ///< sum VR^2 + VL^2
  double wheel_step_sq = 0;  ///< sum (VR[k] - VR[k-1])^2 + (VL[k] - VL[k-1])^2
};

/// One rollout of a batch: a loop and the controller parameters it runs with (its
/// NumParameters() entries; the caller keeps both alive during the call).
struct BatchLane {
  const ClosedLoop<double>* loop = nullptr;
  const double* params = nullptr;
};

/// True when `loop` runs in SIMD lanes: an MLP controller (any inputs, hidden size, output
/// mode, limit; bipolar-sigmoid, logistic or tanh), the euler or exact_zoh integrator.
/// Otherwise `why` (if not null) says what is not covered.
bool BatchRolloutSupports(const ClosedLoop<double>& loop, std::string* why = nullptr);

/// True when both loops are supported and may share a SIMD chunk (the same controller
/// structure and integrator).
bool BatchRolloutCompatible(const ClosedLoop<double>& a, const ClosedLoop<double>& b);

/// sums[i] = the sums of lanes[i]'s rollout. Consecutive compatible lanes share SIMD chunks;
/// a chunk of one lane, and every unsupported loop, runs as a single rollout. Thread-safe;
/// allocation-free once the calling thread's scratch has grown. `sums` has lanes.size() entries.
void RunRolloutBatch(std::span<const BatchLane> lanes, std::span<RolloutSums> sums);

/// The same sums for one loop through ClosedLoop::Run: the oracle the batch is tested against
/// and its fallback.
RolloutSums RunRolloutSums(const ClosedLoop<double>& loop, const double* params);

/// Doubles per SIMD vector of the instruction set the batch runs on here.
int BatchRolloutLanes();
/// That instruction set: "avx512", "avx2", "sse4", "ssse3", "emu128" or "scalar".
std::string BatchRolloutIsa();

}  // namespace kinetune::models
