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
// step, robot and actuators, and may run on a perturbed real robot (perturbation.h: measured-
// pose noise, wheel-speed gains and noise) as ClosedLoop::Run's perturbed form does, for the
// Monte Carlo of robustness evaluation. Loops the kernel does not cover (BatchRolloutSupports)
// run one by one through ClosedLoop::Run, with the same results.
//
// A nominal lane may also keep a trace of what its rollout computed that a derivative pass
// would compute again (the heading's sin and cos, the network's hidden values and outputs):
// the forward sweep of a gradient then runs in the lanes, and the pass replays the trace
// (toolbox/problem/rollout_derivatives.h).

#include <span>
#include <string>

#include "kinetune/models/closed_loop.h"

namespace kinetune::models {

/// What an objective needs of one rollout, summed over k in ClosedLoop order as
/// TrackingObjective sums them: the global errors e[k] and the applied wheel speeds u[k]
/// (u[-1] = 0; on a perturbed robot, the speeds its wheels made). Then what robustness
/// evaluation watches: the largest position error and whether the run keeps to a tube of the
/// lane's radius around the reference.
struct RolloutSums {
  double error_sq = 0;       ///< sum ex^2 + ey^2 + eth^2
  double wheel_sq = 0;       ///< sum VR^2 + VL^2
  double wheel_step_sq = 0;  ///< sum (VR[k] - VR[k-1])^2 + (VL[k] - VL[k-1])^2
  /// max over k of ex^2 + ey^2, as std::max(max, step) keeps it (a NaN step leaves it).
  double max_position_sq = 0;
  bool finite = true;         ///< every ex^2 + ey^2 and eth finite
  bool entered_tube = false;  ///< some step has ex^2 + ey^2 <= tube_radius_m^2
  bool left_tube = false;     ///< a step after the first such step does not
  bool traced = false;        ///< the lane ran in SIMD lanes and its trace was written
};

/// Step k's record in a lane's trace (BatchLane::trace), BatchTraceStride(loop) doubles: libm's
/// cos and sin of the heading theta[k], then what the MLP's derivatives replay
/// (MlpDerivatives::Replay): the network's two raw outputs and its h hidden values F(z_j).
enum BatchTraceField : int {
  kTraceCos,
  kTraceSin,
  kTraceNetwork,  ///< raw outputs o0, o1, then F(z_0), ..., F(z_{h-1})
};

/// One rollout of a batch: a loop and the controller parameters it runs with (its
/// NumParameters() entries), optionally on a perturbed robot. The caller keeps all of it
/// alive during the call.
struct BatchLane {
  const ClosedLoop<double>* loop = nullptr;
  const double* params = nullptr;
  /// Null: the nominal loop. Otherwise ClosedLoop::Run(params, *perturbation, ...)'s rollout;
  /// RunRolloutBatch throws std::invalid_argument, as Run does, if it does not fit the horizon.
  const LoopPerturbation* perturbation = nullptr;
  /// The tube of RolloutSums::entered_tube and left_tube.
  double tube_radius_m = 0;
  /// Null: none. Otherwise horizon x BatchTraceStride(*loop) doubles, step k's record at
  /// trace + k x stride, written when the lane runs in SIMD lanes (RolloutSums::traced; a lane
  /// that runs alone, through ClosedLoop::Run, leaves it untouched). Nominal lanes only:
  /// RunRolloutBatch throws std::invalid_argument for a perturbed lane with a trace.
  double* trace = nullptr;
  /// The lane runs for its trace only: where it would run alone (ClosedLoop::Run, which keeps
  /// no trace) it does not run at all, and its sums are left as they were (traced false).
  bool trace_only = false;
  /// Null: the loop's model. Otherwise the run is on this physics plant (plant.h), alone,
  /// through ClosedLoop::Run's plant forms (with `perturbation`'s noise when it is set).
  PlantSession* plant = nullptr;
};

/// Doubles per step of a lane's trace: 4 + the network's hidden size (0 when
/// !BatchRolloutSupports(loop)).
int BatchTraceStride(const ClosedLoop<double>& loop);

/// True when `loop` runs in SIMD lanes: a controller that offers them (Controller::Lanes(): an
/// MLP of any inputs, hidden size, output mode, limit and activation, alone or under a law it
/// corrects, as kanayama_residual's), the euler or exact_zoh integrator, no receding horizon.
/// Otherwise `why` (if not null) says what is not covered.
bool BatchRolloutSupports(const ClosedLoop<double>& loop, std::string* why = nullptr);

/// True when both loops are supported and may share a SIMD chunk (the same controller
/// structure and integrator).
bool BatchRolloutCompatible(const ClosedLoop<double>& a, const ClosedLoop<double>& b);

/// sums[i] = the sums of lanes[i]'s rollout. Consecutive compatible lanes share SIMD chunks;
/// a chunk of one lane, and every unsupported loop, runs as a single rollout. Thread-safe;
/// allocation-free once the calling thread's scratch has grown. `sums` has lanes.size() entries.
void RunRolloutBatch(std::span<const BatchLane> lanes, std::span<RolloutSums> sums);

/// The same sums for one lane through ClosedLoop::Run: the oracle the batch is tested against
/// and its fallback.
RolloutSums RunRolloutSums(const BatchLane& lane);

/// Doubles per SIMD vector of the instruction set the batch runs on here.
int BatchRolloutLanes();
/// BatchRolloutLanes() never exceeds it.
inline constexpr int kBatchRolloutMaxLanes = 16;
/// That instruction set: "avx512", "avx2", "sse4", "ssse3", "emu128" or "scalar".
std::string BatchRolloutIsa();

}  // namespace kinetune::models
