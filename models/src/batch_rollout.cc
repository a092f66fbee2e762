// The batched rollout (batch_rollout.h). Google Highway compiles the kernel below once per
// instruction set (foreach_target.h re-includes this file) and picks one at run time. The
// build has no FMA contraction and no -ffast-math, so every target computes the same bits as
// the scalar loop: the step itself is the scalar loop's source (loop_step-inl.h, and the laws'
// -inl.h files) compiled for this target's vectors; what the kernel adds is its own (the
// network's forward pass, the same operations as MlpForward and exp_kernel.h in the same order;
// the sums, the masks of lanes past their horizon, the traces).

#ifndef KINETUNE_MODELS_BATCH_ROLLOUT_SHARED_
#define KINETUNE_MODELS_BATCH_ROLLOUT_SHARED_

#include <algorithm>
#include <array>
#include <cctype>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <numbers>
#include <optional>
#include <type_traits>
#include <utility>
#include <vector>

#include "kinetune/models/batch_rollout.h"
#include "kinetune/models/exact_zoh_integrator.h"
#include "kinetune/models/diff_drive.h"
#include "kinetune/models/mlp_structure.h"
#include "kinetune/models/mlp_forward.h"

#include "exp_kernel.h"

namespace kinetune::models::batch_internal {

// A chunk has at most this many lanes (x86's widest vectors hold 8 doubles).
constexpr int kMaxLanes = kBatchRolloutMaxLanes;

// The network a loop's controller offers the lanes (Controller::Lanes()).
std::optional<LaneNetwork> NetworkOf(const ClosedLoop<double>& loop) {
  return loop.controller().Lanes();
}

// The step a loop's integrator offers the lanes (Integrator::Lanes()).
std::optional<LaneStepper> StepperOf(const ClosedLoop<double>& loop) {
  return loop.integrator().Lanes();
}

// The calling thread's interleaved weights: entry (index * lanes + lane) is entry `index` of
// lane's prepared workspace (PrepareMlpWorkspace). Grown once.
double* ThreadWeights(std::size_t size) {
  thread_local std::vector<double> buffer;
  if (buffer.size() < size) buffer.resize(size);
  return buffer.data();
}

// Doubles per step of a trace (batch_rollout.h's BatchTraceField) for h hidden nodes.
constexpr int TraceStride(int hidden) { return kTraceNetwork + 2 + hidden; }

// The calling thread's hidden values of a traced chunk's step: entry ((v * h + j) * lanes +
// lane) is node j's F(z_j) in vector v. Grown once.
double* ThreadHidden(std::size_t size) {
  thread_local std::vector<double> buffer;
  if (buffer.size() < size) buffer.resize(size);
  return buffer.data();
}

}  // namespace kinetune::models::batch_internal

#endif  // KINETUNE_MODELS_BATCH_ROLLOUT_SHARED_

// The chunk keeps vectors in arrays, which the sizeless vectors of SVE and RVV cannot be.
#ifndef HWY_DISABLED_TARGETS
#define HWY_DISABLED_TARGETS (HWY_SVE | HWY_SVE2 | HWY_SVE_256 | HWY_SVE2_128 | HWY_RVV)
#endif
#undef HWY_TARGET_INCLUDE
#define HWY_TARGET_INCLUDE "batch_rollout.cc"
#include <hwy/foreach_target.h>  // IWYU pragma: keep
#include <hwy/highway.h>

#include "libm_sincos-inl.h"
#include "mlp_kernel-inl.h"

HWY_BEFORE_NAMESPACE();
namespace kinetune::models::HWY_NAMESPACE {
namespace {

namespace hn = hwy::HWY_NAMESPACE;

// The vocabulary the loop's step is written in (loop_step-inl.h), on this target's vectors: a
// double beside a vector is that number in every lane, a choice by value is IfThenElse, and
// masks combine with && and || (both sides evaluated). Highway gives the vectors' own +, -, *,
// / and comparisons. Declared before the step's source, whose templates find them by ordinary
// lookup (a template restricted to Highway vectors: DFromV fails for anything else).
template <class V, class D = hn::DFromV<V>>
HWY_INLINE V operator+(V a, double b) { return hn::Add(a, hn::Set(D(), b)); }
template <class V, class D = hn::DFromV<V>>
HWY_INLINE V operator+(double a, V b) { return hn::Add(hn::Set(D(), a), b); }
template <class V, class D = hn::DFromV<V>>
HWY_INLINE V operator-(V a, double b) { return hn::Sub(a, hn::Set(D(), b)); }
template <class V, class D = hn::DFromV<V>>
HWY_INLINE V operator-(V a) { return hn::Neg(a); }
template <class V, class D = hn::DFromV<V>>
HWY_INLINE V operator*(V a, double b) { return hn::Mul(a, hn::Set(D(), b)); }
template <class V, class D = hn::DFromV<V>>
HWY_INLINE V operator*(double a, V b) { return hn::Mul(hn::Set(D(), a), b); }
template <class V, class D = hn::DFromV<V>>
HWY_INLINE auto operator>(V a, double b) { return hn::Gt(a, hn::Set(D(), b)); }
template <class M, class = decltype(hn::VecFromMask(std::declval<M>()))>
HWY_INLINE M operator&&(M a, M b) { return hn::And(a, b); }
template <class M, class = decltype(hn::VecFromMask(std::declval<M>()))>
HWY_INLINE M operator||(M a, M b) { return hn::Or(a, b); }
template <class M, class V>
HWY_INLINE V Select(M condition, V if_true, V if_false) {
  return hn::IfThenElse(condition, if_true, if_false);
}
template <class V>
HWY_INLINE V Select(bool condition, V if_true, V if_false) {
  return condition ? if_true : if_false;
}

// The loop's step (loop_step.h), compiled for this target's vectors. Its functions are called
// as `(Name)(...)`: argument-dependent lookup would find kinetune::models' scalar copy too.
#include "kinetune/models/loop_step-inl.h"
// The laws a network's lanes may add theirs to (LaneLaw::Kind), likewise.
#include "kinetune/models/kanayama_law-inl.h"

using batch_internal::kMaxLanes;
// The widest vectors, and 4 lanes for chunks of 3 or 4 (at AVX2 width on an AVX-512 machine:
// half the work of a full vector for the same lanes).
using DWide = hn::CappedTag<double, kMaxLanes>;
using DQuad = hn::CappedTag<double, 4>;

// MlpForward (mlp_forward.cc) lane by lane, for kV vectors of lanes at once (more independent
// chains in flight): every node sums its products in input order; each output sums four
// interleaved partial sums, node j into sum j % 4, padded nodes included. w[v] is vector v's
// interleaved workspace, x[v * kMaxInputs + i] its input i; kInputs, kHidden > 0 fix the sizes
// at compile time. `hidden`, if not null, receives vector v's F(z_j) at (v * h + j) * Lanes(d).
template <int kInputs, int kHidden, int kV, class D, class V = hn::Vec<D>>
HWY_INLINE void Forward(D d, const double* const* w, const V* x, int run_inputs, int run_hidden,
                        Activation activation, double* hidden, V* out0, V* out1) {
  constexpr int kStride = MlpStructure::kMaxInputs;
  const int m = kInputs > 0 ? kInputs : run_inputs;
  const int h = kHidden > 0 ? kHidden : run_hidden;
  const int hp = MlpPaddedHidden(h);
  const size_t n = hn::Lanes(d);
  // Offsets into a workspace: V^T (i * hp + j) * n, then B1, W row 0, W row 1, B2 (j * n).
  const size_t b1 = static_cast<size_t>(m) * hp * n;
  const size_t w0 = b1 + static_cast<size_t>(hp) * n;
  const size_t w1 = w0 + static_cast<size_t>(hp) * n;
  const size_t b2 = w1 + static_cast<size_t>(hp) * n;
  V acc0[kV][4], acc1[kV][4];
  HWY_UNROLL(8)
  for (int v = 0; v < kV; ++v) {
    HWY_UNROLL(8)
    for (int l = 0; l < 4; ++l) acc0[v][l] = acc1[v][l] = hn::Zero(d);
  }
  const auto weight = [&](int v, int i, int j) HWY_ATTR {
    return hn::LoadU(d, w[v] + (static_cast<size_t>(i) * hp + j) * n);
  };
  const auto add_node = [&](int v, int j, V z, int sum) HWY_ATTR __attribute__((always_inline)) {
    const V hj = Activate(d, activation, hn::Sub(z, hn::LoadU(d, w[v] + b1 + j * n)));
    if (hidden != nullptr) hn::StoreU(hj, d, hidden + (static_cast<size_t>(v) * h + j) * n);
    acc0[v][sum] = hn::Add(acc0[v][sum], hn::Mul(hn::LoadU(d, w[v] + w0 + j * n), hj));
    acc1[v][sum] = hn::Add(acc1[v][sum], hn::Mul(hn::LoadU(d, w[v] + w1 + j * n), hj));
  };
  // Nodes j .. j + kNodes - 1 of every vector at once: kNodes kV independent chains, in
  // registers (8 nodes for one vector: 4 leave its step waiting on each group's exp). Node j
  // still adds into sum j % 4, in node order.
  constexpr int kNodes = kV == 1 ? 8 : 4;
  int j = 0;
  for (; j + kNodes <= h; j += kNodes) {
    V z[kV][kNodes];
    HWY_UNROLL(8)
    for (int v = 0; v < kV; ++v) {
      HWY_UNROLL(8)
      for (int l = 0; l < kNodes; ++l) z[v][l] = hn::Mul(weight(v, 0, j + l), x[v * kStride]);
    }
    HWY_UNROLL(16)
    for (int i = 1; i < m; ++i) {
      HWY_UNROLL(8)
      for (int v = 0; v < kV; ++v) {
        HWY_UNROLL(8)
        for (int l = 0; l < kNodes; ++l) {
          z[v][l] = hn::Add(z[v][l], hn::Mul(weight(v, i, j + l), x[v * kStride + i]));
        }
      }
    }
    HWY_UNROLL(8)
    for (int l = 0; l < kNodes; ++l) {
      HWY_UNROLL(8)
      for (int v = 0; v < kV; ++v) add_node(v, j + l, z[v][l], l % 4);
    }
  }
  for (; j < h; ++j) {
    HWY_UNROLL(8)
    for (int v = 0; v < kV; ++v) {
      V z = hn::Mul(weight(v, 0, j), x[v * kStride]);
      for (int i = 1; i < m; ++i) z = hn::Add(z, hn::Mul(weight(v, i, j), x[v * kStride + i]));
      add_node(v, j, z, j % 4);
    }
  }
  HWY_UNROLL(8)
  for (int v = 0; v < kV; ++v) {
    int jp = j;
    if (h < hp) {
      // The padding nodes' weights are all +0 (PrepareMlpWorkspace), so each computes the same
      // +0 * x sums and the same product: computed once, added where each would add it.
      V z = hn::Mul(hn::Zero(d), x[v * kStride]);
      for (int i = 1; i < m; ++i) z = hn::Add(z, hn::Mul(hn::Zero(d), x[v * kStride + i]));
      const V c = hn::Mul(hn::Zero(d), Activate(d, activation, hn::Sub(z, hn::Zero(d))));
      for (; jp < hp; ++jp) {
        acc0[v][jp % 4] = hn::Add(acc0[v][jp % 4], c);
        acc1[v][jp % 4] = hn::Add(acc1[v][jp % 4], c);
      }
    }
    out0[v] = hn::Sub(hn::Add(hn::Add(acc0[v][0], acc0[v][1]), hn::Add(acc0[v][2], acc0[v][3])),
                      hn::LoadU(d, w[v] + b2));
    out1[v] = hn::Sub(hn::Add(hn::Add(acc1[v][0], acc1[v][1]), hn::Add(acc1[v][2], acc1[v][3])),
                      hn::LoadU(d, w[v] + b2 + n));
  }
}

// WrapAngle (tracking_error.h), lane by lane: angles inside (-pi, pi] and non-finite ones
// pass unchanged; the others are shifted by whole turns, then by one more where rounding left
// them a hair outside.
template <class D, class V = hn::Vec<D>>
HWY_INLINE V Wrap(D d, V a) {
  const V pi = hn::Set(d, std::numbers::pi);
  const V two_pi = hn::Set(d, 2 * std::numbers::pi);
  const auto keep =
      hn::Or(hn::And(hn::Gt(a, hn::Neg(pi)), hn::Le(a, pi)), hn::Not(hn::IsFinite(a)));
  if (hn::AllTrue(d, keep)) return a;
  const V turns = hn::Ceil(hn::Div(hn::Sub(a, pi), two_pi));
  V wrapped = hn::Sub(a, hn::Mul(two_pi, turns));
  wrapped = hn::IfThenElse(hn::Gt(wrapped, pi), hn::Sub(wrapped, two_pi), wrapped);
  wrapped = hn::IfThenElse(hn::Le(wrapped, hn::Neg(pi)), hn::Add(wrapped, two_pi), wrapped);
  return hn::IfThenElse(keep, a, wrapped);
}

// A chunk holds up to kV vectors of lanes; kVectorsMax bounds kV.
constexpr int kVectorsMax = 2;
constexpr int kChunkLanes = kVectorsMax * kMaxLanes;

// Per-lane values of a chunk, as arrays the kernel loads into vectors.
struct LaneValues {
  alignas(64) double dt[kChunkLanes];
  alignas(64) double axle[kChunkLanes];             // the loop's robot (ToTwist)
  alignas(64) double controller_axle[kChunkLanes];  // the controller's robot (output stage)
  alignas(64) double law_axle[kChunkLanes];         // the law's robot (a residual's base)
  alignas(64) double gains[3][kChunkLanes];         // the law's gains (Kanayama's kx, ky, kth)
  alignas(64) double max_speed[kChunkLanes];        // actuators; 0: none
  alignas(64) double max_step[kChunkLanes];         // actuators' amax * dt; 0: none
  alignas(64) double delay[kChunkLanes];            // 1: one-step delay
  alignas(64) double lag_mean[kChunkLanes];         // the servo lag's factors (ServoLagOver)
  alignas(64) double lag_last[kChunkLanes];
  alignas(64) double lagged[kChunkLanes];           // 1: the lane's servo lags
  alignas(64) double horizon[kChunkLanes];          // 0 for padding lanes: never active
  alignas(64) double x0[kChunkLanes], y0[kChunkLanes], th0[kChunkLanes];
  alignas(64) double gain_r[kChunkLanes], gain_l[kChunkLanes];  // perturbation's; 1: none
  alignas(64) double pose_noisy[kChunkLanes];                    // 1: pose_noise[l] is read
  alignas(64) double wheel_noisy[kChunkLanes];                   // 1: wheel_noise[l] is read
  alignas(64) double tube_sq[kChunkLanes];
  const double* pose_noise[kChunkLanes];   // 3 per step, or null
  const double* wheel_noise[kChunkLanes];  // 2 per step, or null
  double* trace[kChunkLanes];               // the lane's trace, or null
  const ReferenceSample* reference[kChunkLanes];
  int lead[kChunkLanes];
  int last_step[kChunkLanes];  // the last k a lane reads the reference at
  int preview[kChunkLanes];    // the controller's PreviewSteps()
  int samples[kChunkLanes];    // the reference's length
};

// The rollouts of `count` <= kV * Lanes(d) lanes, lane l in vector l / Lanes(d). Each phase of a
// step runs for every vector before the next phase, so that the vectors' independent work
// interleaves.
template <int kInputs, int kHidden, int kV, class D>
void RunChunk(D d, const BatchLane* lanes, size_t count, RolloutSums* sums) {
  using V = hn::Vec<D>;
  using M = hn::Mask<D>;
  const size_t n = hn::Lanes(d);
  const size_t total = kV * n;
  const ClosedLoop<double>& first = *lanes[0].loop;
  const LaneNetwork network = *batch_internal::NetworkOf(first);
  const MlpStructure& structure = *network.structure;
  // A residual policy's law, whose gains come first in the decision vector.
  const bool with_law = network.law.has_value();
  const int law_parameters = with_law ? network.law->num_parameters : 0;
  const int m = structure.NumInputs();
  const int h = structure.hidden_size;
  const LaneStepper stepper = *batch_internal::StepperOf(first);

  // Per-lane values; padding lanes copy lane 0 and stay inactive.
  LaneValues p;
  bool transparent = true;
  bool any_lag = false;
  bool one_reference = true;
  bool perturbed = false;        // some lane's wheels are the real robot's
  bool any_pose_noise = false;   // some lane's controller sees a noisy pose
  bool any_wheel_noise = false;
  bool any_trace = false;
  int steps = 0;
  for (size_t l = 0; l < total; ++l) {
    const BatchLane& lane = lanes[l < count ? l : 0];
    const ClosedLoop<double>& loop = *lane.loop;
    const LoopTiming& timing = loop.timing();
    const ActuatorParams& actuators = loop.actuators();
    p.dt[l] = timing.dt_s;
    p.axle[l] = loop.robot().axle_length_m;
    const LaneNetwork lane_network = *batch_internal::NetworkOf(loop);
    p.controller_axle[l] = lane_network.robot->axle_length_m;
    p.law_axle[l] = with_law ? lane_network.law->robot->axle_length_m : 0.0;
    for (int g = 0; g < 3; ++g) p.gains[g][l] = g < law_parameters ? lane.params[g] : 0.0;
    p.max_speed[l] = actuators.max_wheel_speed_mps;
    p.max_step[l] = actuators.max_wheel_acceleration_mps2 * timing.dt_s;
    p.delay[l] = actuators.delay_steps == 1 ? 1.0 : 0.0;
    const ServoLagFactors lag = ServoLagOver(actuators.servo_time_constant_s, timing.dt_s);
    p.lag_mean[l] = lag.mean;
    p.lag_last[l] = lag.last;
    p.lagged[l] = actuators.HasServoLag() ? 1.0 : 0.0;
    any_lag = any_lag || actuators.HasServoLag();
    p.horizon[l] = l < count ? timing.horizon : 0;
    p.x0[l] = loop.initial_pose().x;
    p.y0[l] = loop.initial_pose().y;
    p.th0[l] = loop.initial_pose().theta;
    const LoopPerturbation* perturbation = lane.perturbation;
    p.gain_r[l] = perturbation != nullptr ? perturbation->wheel_speed_gain[0] : 1.0;
    p.gain_l[l] = perturbation != nullptr ? perturbation->wheel_speed_gain[1] : 1.0;
    p.pose_noise[l] = perturbation != nullptr && !perturbation->pose_noise.empty()
                          ? perturbation->pose_noise.data() : nullptr;
    p.wheel_noise[l] = perturbation != nullptr && !perturbation->wheel_speed_noise.empty()
                           ? perturbation->wheel_speed_noise.data() : nullptr;
    p.pose_noisy[l] = p.pose_noise[l] != nullptr ? 1.0 : 0.0;
    p.wheel_noisy[l] = p.wheel_noise[l] != nullptr ? 1.0 : 0.0;
    p.tube_sq[l] = lane.tube_radius_m * lane.tube_radius_m;
    perturbed = perturbed || perturbation != nullptr;
    any_pose_noise = any_pose_noise || p.pose_noise[l] != nullptr;
    any_wheel_noise = any_wheel_noise || p.wheel_noise[l] != nullptr;
    p.trace[l] = l < count ? lane.trace : nullptr;
    any_trace = any_trace || p.trace[l] != nullptr;
    p.reference[l] = loop.reference().data();
    p.lead[l] = timing.reference_lead;
    p.last_step[l] = timing.horizon - 1;
    p.preview[l] = loop.controller().PreviewSteps();
    p.samples[l] = static_cast<int>(loop.reference().size());
    transparent = transparent && actuators.IsTransparent();
    one_reference = one_reference && p.reference[l] == p.reference[0] && p.lead[l] == p.lead[0] &&
                    p.preview[l] == p.preview[0];
    steps = std::max(steps, timing.horizon);
  }

  // The interleaved weights, a workspace per vector.
  const int workspace_size = MlpWorkspaceSize(m, h);
  double* weights = batch_internal::ThreadWeights(static_cast<size_t>(workspace_size) * total);
  const double* workspace[kV];
  {
    alignas(64) std::array<double, Controller<double>::kMaxWorkspace> own;
    for (size_t l = 0; l < total; ++l) {
      PrepareMlpWorkspace(lanes[l < count ? l : 0].params + law_parameters, m, h, own.data());
      double* target = weights + (l / n) * static_cast<size_t>(workspace_size) * n + l % n;
      for (int i = 0; i < workspace_size; ++i) target[static_cast<size_t>(i) * n] = own[i];
    }
    for (int v = 0; v < kV; ++v)
      workspace[v] = weights + v * static_cast<size_t>(workspace_size) * n;
  }
  int pick[MlpStructure::kMaxInputs];
  for (int i = 0; i < m; ++i) pick[i] = static_cast<int>(structure.inputs[i]);
  const ControllerOutput output = structure.output;
  const V limit = hn::Set(d, structure.wheel_speed_limit_mps);
  const V sum_limit = hn::Set(d, network.sum_limit_mps);
  const V half = hn::Set(d, 0.5);
  const int trace_stride = batch_internal::TraceStride(h);
  double* hidden = any_trace ? batch_internal::ThreadHidden(static_cast<size_t>(kV) * h * n)
                             : nullptr;

  V dt[kV], axle[kV], half_axle[kV], max_speed[kV], max_step[kV], horizon[kV];
  V law_half_axle[kV], kx[kV], ky[kV], kth[kV];
  V gain_r[kV], gain_l[kV], tube_sq[kV];
  M delayed[kV], pose_noisy[kV], wheel_noisy[kV], lagged[kV];
  V lag_mean[kV], lag_last[kV];
  V max_position_sq[kV];
  M finite[kV], entered[kV], left[kV];
  V qx[kV], qy[kV], qth[kV];
  V em_x[kV], em_y[kV], em_th[kV];                                    // em[k-1]
  V prev_cr[kV], prev_cl[kV];                                          // c[k-1]
  V pending_r[kV], pending_l[kV], applied_r[kV], applied_l[kV];        // actuators' state
  V prev_ur[kV], prev_ul[kV];                                          // u[k-1], for the sums
  V error_sq[kV], wheel_sq[kV], wheel_step_sq[kV];
  for (int v = 0; v < kV; ++v) {
    const size_t o = v * n;
    dt[v] = hn::Load(d, p.dt + o);
    axle[v] = hn::Load(d, p.axle + o);
    half_axle[v] = hn::Mul(hn::Load(d, p.controller_axle + o), half);
    law_half_axle[v] = hn::Mul(hn::Load(d, p.law_axle + o), half);
    kx[v] = hn::Load(d, p.gains[0] + o);
    ky[v] = hn::Load(d, p.gains[1] + o);
    kth[v] = hn::Load(d, p.gains[2] + o);
    max_speed[v] = hn::Load(d, p.max_speed + o);
    max_step[v] = hn::Load(d, p.max_step + o);
    delayed[v] = hn::Gt(hn::Load(d, p.delay + o), hn::Zero(d));
    lagged[v] = hn::Gt(hn::Load(d, p.lagged + o), hn::Zero(d));
    lag_mean[v] = hn::Load(d, p.lag_mean + o);
    lag_last[v] = hn::Load(d, p.lag_last + o);
    horizon[v] = hn::Load(d, p.horizon + o);
    gain_r[v] = hn::Load(d, p.gain_r + o);
    gain_l[v] = hn::Load(d, p.gain_l + o);
    tube_sq[v] = hn::Load(d, p.tube_sq + o);
    pose_noisy[v] = hn::Gt(hn::Load(d, p.pose_noisy + o), hn::Zero(d));
    wheel_noisy[v] = hn::Gt(hn::Load(d, p.wheel_noisy + o), hn::Zero(d));
    max_position_sq[v] = hn::Zero(d);
    finite[v] = hn::Eq(hn::Zero(d), hn::Zero(d));
    entered[v] = left[v] = hn::Lt(hn::Zero(d), hn::Zero(d));
    qx[v] = hn::Load(d, p.x0 + o);
    qy[v] = hn::Load(d, p.y0 + o);
    qth[v] = hn::Load(d, p.th0 + o);
    em_x[v] = em_y[v] = em_th[v] = prev_cr[v] = prev_cl[v] = hn::Zero(d);
    pending_r[v] = pending_l[v] = applied_r[v] = applied_l[v] = hn::Zero(d);
    prev_ur[v] = prev_ul[v] = error_sq[v] = wheel_sq[v] = wheel_step_sq[v] = hn::Zero(d);
  }

  alignas(64) double a[10][kChunkLanes];
  alignas(64) double a_buffer[2][kChunkLanes];  // one vector's lanes, for the per-lane Sinc
  alignas(64) double noise[5][kChunkLanes];  // step k's pose (x, y, theta), wheel (r, l) noise
  const internal::SinCosTable& trig_table = internal::TheSinCosTable();
  // Lanes of vector v that hold a rollout; the rest are padding, never worth a libm call.
  size_t live[kV];
  for (int v = 0; v < kV; ++v) live[v] = count > v * n ? std::min(n, count - v * n) : 0;
  // The twist ahead is read only by previewing controllers (all of a chunk's or none: its
  // lanes share the inputs); otherwise its vectors stay zero and are never picked.
  const bool previews = p.preview[0] > 0;
  // The pose ahead likewise, read only by a network that reads the error ahead.
  const bool reads_ahead = ReadsErrorAhead(structure.inputs);
  V rx[kV], ry[kV], rth[kV], rv[kV], rw[kV], ex[kV], ey[kV], eth[kV], c[kV], s[kV];
  V rv_ahead[kV], rw_ahead[kV], rx_ahead[kV], ry_ahead[kV], rth_ahead[kV];
  for (int v = 0; v < kV; ++v) {
    rv_ahead[v] = rw_ahead[v] = rx_ahead[v] = ry_ahead[v] = rth_ahead[v] = hn::Zero(d);
  }
  const auto wrap = [d](V angle) HWY_ATTR { return Wrap(d, angle); };
  V x[kV * MlpStructure::kMaxInputs], o0[kV], o1[kV];
  for (int k = 0; k < steps; ++k) {
    if (one_reference) {
      const ReferenceSample& r = p.reference[0][k + p.lead[0]];
      for (int v = 0; v < kV; ++v) {
        rx[v] = hn::Set(d, r.pose.x);
        ry[v] = hn::Set(d, r.pose.y);
        rth[v] = hn::Set(d, r.pose.theta);
        rv[v] = hn::Set(d, r.twist.v);
        rw[v] = hn::Set(d, r.twist.omega);
      }
      if (previews) {
        const ReferenceSample& ahead =
            p.reference[0][PreviewIndex(k + p.lead[0], p.preview[0], p.samples[0])];
        for (int v = 0; v < kV; ++v) {
          rv_ahead[v] = hn::Set(d, ahead.twist.v);
          rw_ahead[v] = hn::Set(d, ahead.twist.omega);
          if (reads_ahead) {
            rx_ahead[v] = hn::Set(d, ahead.pose.x);
            ry_ahead[v] = hn::Set(d, ahead.pose.y);
            rth_ahead[v] = hn::Set(d, ahead.pose.theta);
          }
        }
      }
    } else {
      for (size_t l = 0; l < total; ++l) {
        const int chased = std::min(k, p.last_step[l]) + p.lead[l];
        const ReferenceSample& r = p.reference[l][chased];
        a[0][l] = r.pose.x;
        a[1][l] = r.pose.y;
        a[2][l] = r.pose.theta;
        a[3][l] = r.twist.v;
        a[4][l] = r.twist.omega;
        if (previews) {
          const ReferenceSample& ahead =
              p.reference[l][PreviewIndex(chased, p.preview[l], p.samples[l])];
          a[5][l] = ahead.twist.v;
          a[6][l] = ahead.twist.omega;
          a[7][l] = ahead.pose.x;
          a[8][l] = ahead.pose.y;
          a[9][l] = ahead.pose.theta;
        }
      }
      for (int v = 0; v < kV; ++v) {
        rx[v] = hn::Load(d, a[0] + v * n);
        ry[v] = hn::Load(d, a[1] + v * n);
        rth[v] = hn::Load(d, a[2] + v * n);
        rv[v] = hn::Load(d, a[3] + v * n);
        rw[v] = hn::Load(d, a[4] + v * n);
        if (previews) {
          rv_ahead[v] = hn::Load(d, a[5] + v * n);
          rw_ahead[v] = hn::Load(d, a[6] + v * n);
        }
        if (reads_ahead) {
          rx_ahead[v] = hn::Load(d, a[7] + v * n);
          ry_ahead[v] = hn::Load(d, a[8] + v * n);
          rth_ahead[v] = hn::Load(d, a[9] + v * n);
        }
      }
    }
    // The perturbations' noise at step k; zero in lanes without it (and past a lane's
    // horizon), where the masks keep the nominal values anyway.
    if (any_pose_noise || any_wheel_noise) {
      for (size_t l = 0; l < total; ++l) {
        const bool in_horizon = l < count && k <= p.last_step[l];
        const double* pose = in_horizon ? p.pose_noise[l] : nullptr;
        const double* wheel = in_horizon ? p.wheel_noise[l] : nullptr;
        for (int i = 0; i < 3; ++i) noise[i][l] = pose != nullptr ? pose[3 * k + i] : 0.0;
        for (int i = 0; i < 2; ++i) noise[3 + i][l] = wheel != nullptr ? wheel[2 * k + i] : 0.0;
      }
    }
    // libm's cos and sin of the heading (TrigOf), to the bit (libm_sincos-inl.h).
    for (int v = 0; v < kV; ++v) SinCosAsLibm(d, qth[v], trig_table, &s[v], &c[v], live[v]);
    for (int v = 0; v < kV; ++v) {
      // The step's errors (loop_step-inl.h's ErrorsFrom, as SeeFrom runs it): e[k], em[k], the
      // error ahead.
      const Pose<V> chased{rx[v], ry[v], rth[v]};
      const Pose<V> ahead{rx_ahead[v], ry_ahead[v], rth_ahead[v]};
      const Pose<V>* ahead_pose = reads_ahead ? &ahead : nullptr;
      const Pose<V> q{qx[v], qy[v], qth[v]};
      Pose<V> global, em, ahead_global, em_ahead;
      (ErrorsFrom)(q, c[v], s[v], chased, wrap, &global, &em);
      if (reads_ahead) (ErrorsFrom)(q, c[v], s[v], ahead, wrap, &ahead_global, &em_ahead);
      ex[v] = global.x;
      ey[v] = global.y;
      eth[v] = global.theta;
      if (any_pose_noise) {
        // The errors of the measured pose, in the measured frame, where a lane has noise.
        const size_t o = v * n;
        const Pose<V> measured{hn::Add(qx[v], hn::Load(d, noise[0] + o)),
                               hn::Add(qy[v], hn::Load(d, noise[1] + o)),
                               hn::Add(qth[v], hn::Load(d, noise[2] + o))};
        V ms, mc;
        SinCosAsLibm(d, measured.theta, trig_table, &ms, &mc, live[v]);
        const SeenErrors<V> noisy = (SeeFrom)(measured, mc, ms, chased, ahead_pose, wrap);
        const auto pick_noisy = [&](Pose<V>* mine, const Pose<V>& theirs) HWY_ATTR {
          mine->x = hn::IfThenElse(pose_noisy[v], theirs.x, mine->x);
          mine->y = hn::IfThenElse(pose_noisy[v], theirs.y, mine->y);
          mine->theta = hn::IfThenElse(pose_noisy[v], theirs.theta, mine->theta);
        };
        pick_noisy(&em, noisy.robot);
        if (reads_ahead) pick_noisy(&em_ahead, noisy.ahead_robot);
      }
      if (k == 0) {
        em_x[v] = em.x;
        em_y[v] = em.y;
        em_th[v] = em.theta;
      }
      // The controller's signals in ControllerSignal's order, the configured ones picked.
      const std::array<V, kNumControllerSignals> signals = (SignalArray)(
          em, Pose<V>{em_x[v], em_y[v], em_th[v]}, WheelSpeeds<V>{prev_cr[v], prev_cl[v]},
          em_ahead, Twist<V>{rv[v], rw[v]}, Twist<V>{rv_ahead[v], rw_ahead[v]});
      for (int i = 0; i < m; ++i) x[v * MlpStructure::kMaxInputs + i] = signals[pick[i]];
      em_x[v] = em.x;
      em_y[v] = em.y;
      em_th[v] = em.theta;
    }
    Forward<kInputs, kHidden, kV>(d, workspace, x, m, h, structure.activation, hidden, o0, o1);
    if (any_trace) {
      for (int v = 0; v < kV; ++v) {
        const size_t o = v * n;
        hn::Store(c[v], d, a[0] + o);
        hn::Store(s[v], d, a[1] + o);
        hn::Store(o0[v], d, a[2] + o);
        hn::Store(o1[v], d, a[3] + o);
      }
      for (size_t l = 0; l < count; ++l) {
        if (p.trace[l] == nullptr || k > p.last_step[l]) continue;
        double* record = p.trace[l] + static_cast<size_t>(k) * trace_stride;
        record[kTraceCos] = a[0][l];
        record[kTraceSin] = a[1][l];
        record[kTraceNetwork] = a[2][l];
        record[kTraceNetwork + 1] = a[3][l];
        const double* node = hidden + (l / n) * static_cast<size_t>(h) * n + l % n;
        double* f = record + kTraceNetwork + 2;
        for (int j = 0; j < h; ++j) f[j] = node[static_cast<size_t>(j) * n];
      }
    }
    for (int v = 0; v < kV; ++v) {
      const auto active = hn::Lt(hn::Set(d, static_cast<double>(k)), horizon[v]);
      // The step after the controller (loop_step-inl.h), as the single rollout runs it: the
      // output stage, the actuators (transparent lanes pass c[k] through unchanged), the
      // speeds the real wheels make (a gain of 1 leaves a nominal lane's speeds as they are).
      const Twist<V> reference{rv[v], rw[v]};
      WheelSpeeds<V> command =
          (OutputStageOf)(output, half_axle[v], limit, reference, o0[v], o1[v]).wheels;
      if (with_law) {
        // A residual policy (residual_controller.h): the law's wheel speeds (of em[k], which
        // em_x, em_y, em_th hold now; libm's cos and sin of its heading) plus the network's,
        // the sum saturated.
        V es, ec;
        SinCosAsLibm(d, em_th[v], trig_table, &es, &ec, live[v]);
        const WheelSpeeds<V> law =
            (KanayamaLawOf)(kx[v], ky[v], kth[v], Pose<V>{em_x[v], em_y[v], em_th[v]}, ec, es,
                            reference, law_half_axle[v]);
        command = (OutputStageOf)(ControllerOutput::kWheelSpeeds, half_axle[v], sum_limit,
                                  reference, law.right + command.right, law.left + command.left)
                      .wheels;
      }
      const V cr = command.right, cl = command.left;
      V ur = cr, ul = cl;
      if (!transparent) {
        const ActuatorTerms<V, M> terms{max_speed[v], max_step[v], delayed[v],
                                        lagged[v],    lag_mean[v], lag_last[v]};
        const auto wheel_r = (ActuateWheel)(cr, pending_r[v], applied_r[v], terms);
        const auto wheel_l = (ActuateWheel)(cl, pending_l[v], applied_l[v], terms);
        ur = wheel_r.u;
        ul = wheel_l.u;
        applied_r[v] = wheel_r.next;
        applied_l[v] = wheel_l.next;
        pending_r[v] = cr;
        pending_l[v] = cl;
      }
      if (perturbed) {
        const size_t o = v * n;
        const V noise_r = any_wheel_noise ? hn::Load(d, noise[3] + o) : hn::Zero(d);
        const V noise_l = any_wheel_noise ? hn::Load(d, noise[4] + o) : hn::Zero(d);
        const WheelSpeeds<V> real = (RealWheelsOf)(WheelSpeeds<V>{ur, ul}, gain_r[v], gain_l[v],
                                                   wheel_noisy[v], noise_r, noise_l);
        ur = real.right;
        ul = real.left;
      }
      // The sums (TrackingObjective) and what robustness watches, in active lanes only.
      const V position_sq = hn::Add(hn::Mul(ex[v], ex[v]), hn::Mul(ey[v], ey[v]));
      const V e2 = hn::Add(position_sq, hn::Mul(eth[v], eth[v]));
      error_sq[v] = hn::IfThenElse(active, hn::Add(error_sq[v], e2), error_sq[v]);
      const auto bad = hn::And(active, hn::Not(hn::And(hn::IsFinite(position_sq),
                                                       hn::IsFinite(eth[v]))));
      finite[v] = hn::AndNot(bad, finite[v]);
      max_position_sq[v] = hn::IfThenElse(hn::And(active, hn::Lt(max_position_sq[v], position_sq)),
                                          position_sq, max_position_sq[v]);
      const auto inside = hn::Le(position_sq, tube_sq[v]);
      left[v] = hn::Or(left[v], hn::And(entered[v], hn::AndNot(inside, active)));
      entered[v] = hn::Or(entered[v], hn::And(active, inside));
      const V u2 = hn::Add(hn::Mul(ur, ur), hn::Mul(ul, ul));
      wheel_sq[v] = hn::IfThenElse(active, hn::Add(wheel_sq[v], u2), wheel_sq[v]);
      const V dr = hn::Sub(ur, prev_ur[v]);
      const V dl = hn::Sub(ul, prev_ul[v]);
      const V du2 = hn::Add(hn::Mul(dr, dr), hn::Mul(dl, dl));
      wheel_step_sq[v] = hn::IfThenElse(active, hn::Add(wheel_step_sq[v], du2), wheel_step_sq[v]);
      prev_ur[v] = ur;
      prev_ul[v] = ul;
      prev_cr[v] = cr;
      prev_cl[v] = cl;
      // The twist and the integrator's step (loop_step-inl.h).
      const Twist<V> twist = (TwistOf)(WheelSpeeds<V>{ur, ul}, axle[v]);
      const Pose<V> q{qx[v], qy[v], qth[v]};
      Pose<V> next;
      if (stepper == LaneStepper::kEuler) {
        next = (EulerStepOf)(q, c[v], s[v], twist, dt[v]);
      } else {
        // libm's cos and sin of the half turn, to the bit; Sinc per lane (its series branch).
        const size_t lanes_here = live[v];
        const auto half_trig = [&](V turn) HWY_ATTR {
          HeadingTrig<V> trig;
          SinCosAsLibm(d, turn, trig_table, &trig.sin, &trig.cos, lanes_here);
          return trig;
        };
        const auto sinc = [&](V half_turn, V sin_a) HWY_ATTR {
          double* turn = a_buffer[0];
          double* half_sin = a_buffer[1];
          hn::Store(half_turn, d, turn);
          hn::Store(sin_a, d, half_sin);
          for (size_t l = 0; l < lanes_here; ++l) turn[l] = Sinc(turn[l], half_sin[l]);
          for (size_t l = lanes_here; l < n; ++l) turn[l] = 0.0;
          return hn::Load(d, turn);
        };
        next = (ArcStepOf)(q, c[v], s[v], twist, dt[v], half_trig, sinc).next;
      }
      qx[v] = next.x;
      qy[v] = next.y;
      qth[v] = next.theta;
    }
  }
  alignas(64) double out[8][kChunkLanes];
  for (int v = 0; v < kV; ++v) {
    const size_t o = v * n;
    hn::Store(error_sq[v], d, out[0] + o);
    hn::Store(wheel_sq[v], d, out[1] + o);
    hn::Store(wheel_step_sq[v], d, out[2] + o);
    hn::Store(max_position_sq[v], d, out[3] + o);
    hn::Store(hn::VecFromMask(d, finite[v]), d, out[4] + o);
    hn::Store(hn::VecFromMask(d, entered[v]), d, out[5] + o);
    hn::Store(hn::VecFromMask(d, left[v]), d, out[6] + o);
  }
  // A mask's true lanes are all ones: a NaN, never equal to 0.
  for (size_t l = 0; l < count; ++l) {
    sums[l] = {out[0][l], out[1][l], out[2][l], out[3][l],
               out[4][l] != 0.0, out[5][l] != 0.0, out[6][l] != 0.0, p.trace[l] != nullptr};
  }
}

}  // namespace

template <int kV, class D>
void RunChunkOf(D d, const BatchLane* lanes, size_t count, RolloutSums* sums) {
  const MlpStructure& structure = *batch_internal::NetworkOf(*lanes[0].loop)->structure;
  if (structure.NumInputs() == 8 && structure.hidden_size == 17) {  // the paper's network
    RunChunk<8, 17, kV>(d, lanes, count, sums);
  } else {
    RunChunk<0, 0, kV>(d, lanes, count, sums);
  }
}

// Splits `lanes` into chunks of consecutive compatible loops, up to two vectors each, and
// runs each chunk at the narrowest width that holds it.
void RunBatchImpl(const BatchLane* lanes, size_t count, RolloutSums* sums) {
  const size_t width = hn::Lanes(DWide());
  size_t begin = 0;
  while (begin < count) {
    const ClosedLoop<double>& first = *lanes[begin].loop;
    if (lanes[begin].plant != nullptr || !BatchRolloutSupports(first)) {
      if (!lanes[begin].trace_only) sums[begin] = RunRolloutSums(lanes[begin]);
      ++begin;
      continue;
    }
    size_t end = begin + 1;
    while (end < count && end - begin < kVectorsMax * width && lanes[end].plant == nullptr &&
           BatchRolloutCompatible(first, *lanes[end].loop)) {
      ++end;
    }
    const size_t chunk = end - begin;
    if (chunk <= 2) {
      // One or two lanes in a vector are no faster than single rollouts (measured with
      // bench/rollout_bench): libm's sin and cos per lane cost the same either way.
      for (size_t l = begin; l < end; ++l) {
        if (!lanes[l].trace_only) sums[l] = RunRolloutSums(lanes[l]);
      }
    } else if (chunk <= hn::Lanes(DQuad())) {
      RunChunkOf<1>(DQuad(), lanes + begin, chunk, sums + begin);
    } else if (chunk <= width) {
      RunChunkOf<1>(DWide(), lanes + begin, chunk, sums + begin);
    } else {
      RunChunkOf<2>(DWide(), lanes + begin, chunk, sums + begin);
    }
    begin = end;
  }
}

int LanesImpl() { return static_cast<int>(hn::Lanes(DWide())); }
const char* IsaImpl() { return hwy::TargetName(HWY_TARGET); }

}  // namespace kinetune::models::HWY_NAMESPACE
HWY_AFTER_NAMESPACE();

#if HWY_ONCE
namespace kinetune::models {

HWY_EXPORT(RunBatchImpl);
HWY_EXPORT(LanesImpl);
HWY_EXPORT(IsaImpl);

bool BatchRolloutSupports(const ClosedLoop<double>& loop, std::string* why) {
  if (loop.receding_horizon().Enabled()) {
    if (why != nullptr) *why = "the loop's commands go through a receding horizon";
    return false;
  }
  const std::optional<LaneNetwork> network = batch_internal::NetworkOf(loop);
  if (!network) {
    if (why != nullptr) *why = "the controller '" + std::string(loop.controller().Name()) +
                               "' offers no network for the lanes";
    return false;
  }
  if (network->law && network->law->num_parameters > 3) {
    if (why != nullptr) *why = "the controller's law has more gains than the lanes hold";
    return false;
  }
  if (!batch_internal::StepperOf(loop)) {
    if (why != nullptr) *why = "the integrator '" + std::string(loop.integrator().Name()) +
                               "' offers no step for the lanes";
    return false;
  }
  return true;
}

bool BatchRolloutCompatible(const ClosedLoop<double>& a, const ClosedLoop<double>& b) {
  if (!BatchRolloutSupports(a) || !BatchRolloutSupports(b)) return false;
  if (batch_internal::StepperOf(a) != batch_internal::StepperOf(b)) return false;
  const LaneNetwork na = *batch_internal::NetworkOf(a);
  const LaneNetwork nb = *batch_internal::NetworkOf(b);
  if (na.law.has_value() != nb.law.has_value() || na.sum_limit_mps != nb.sum_limit_mps) {
    return false;
  }
  if (na.law &&
      (na.law->kind != nb.law->kind || na.law->num_parameters != nb.law->num_parameters)) {
    return false;
  }
  const MlpStructure& sa = *na.structure;
  const MlpStructure& sb = *nb.structure;
  return sa.inputs == sb.inputs && sa.hidden_size == sb.hidden_size &&
         sa.activation == sb.activation && sa.output == sb.output &&
         sa.wheel_speed_limit_mps == sb.wheel_speed_limit_mps;
}

RolloutSums RunRolloutSums(const BatchLane& lane) {
  RolloutSums sums;
  WheelSpeeds<double> previous{0.0, 0.0};
  const double tube_sq = lane.tube_radius_m * lane.tube_radius_m;
  const auto visit = [&](const StepRecord<double>& s) {
    const double position_sq = s.error.x * s.error.x + s.error.y * s.error.y;
    sums.error_sq += position_sq + s.error.theta * s.error.theta;
    sums.wheel_sq += s.wheels.right * s.wheels.right + s.wheels.left * s.wheels.left;
    const double d_right = s.wheels.right - previous.right;
    const double d_left = s.wheels.left - previous.left;
    sums.wheel_step_sq += d_right * d_right + d_left * d_left;
    previous = s.wheels;
    if (!std::isfinite(position_sq) || !std::isfinite(s.error.theta)) sums.finite = false;
    sums.max_position_sq = std::max(sums.max_position_sq, position_sq);
    if (position_sq <= tube_sq) {
      sums.entered_tube = true;
    } else if (sums.entered_tube) {
      sums.left_tube = true;
    }
  };
  const ClosedLoop<double>& loop = *lane.loop;
  const std::span<const double> params(lane.params,
                                       static_cast<std::size_t>(loop.NumParameters()));
  if (lane.plant != nullptr && lane.perturbation != nullptr) {
    loop.Run(params, *lane.perturbation, *lane.plant, visit);
  } else if (lane.plant != nullptr) {
    loop.Run(params, *lane.plant, visit);
  } else if (lane.perturbation != nullptr) {
    loop.Run(params, *lane.perturbation, visit);
  } else {
    loop.Run(params, visit);
  }
  return sums;
}

void RunRolloutBatch(std::span<const BatchLane> lanes, std::span<RolloutSums> sums) {
  if (sums.size() != lanes.size()) {
    throw std::invalid_argument("RunRolloutBatch: " + std::to_string(lanes.size()) +
                                " lanes but " + std::to_string(sums.size()) + " sums");
  }
  for (const BatchLane& lane : lanes) {
    std::string error;
    if (lane.perturbation != nullptr &&
        !lane.perturbation->IsValid(lane.loop->timing().horizon, &error)) {
      throw std::invalid_argument(error);  // as ClosedLoop::Run's, before any lane runs
    }
    if (lane.perturbation != nullptr && lane.trace != nullptr) {
      throw std::invalid_argument("RunRolloutBatch: a perturbed lane cannot keep a trace (the "
                                  "derivative passes replay nominal rollouts only)");
    }
  }
  HWY_DYNAMIC_DISPATCH(RunBatchImpl)(lanes.data(), lanes.size(), sums.data());
}

int BatchTraceStride(const ClosedLoop<double>& loop) {
  if (!BatchRolloutSupports(loop)) return 0;
  return batch_internal::TraceStride(batch_internal::NetworkOf(loop)->structure->hidden_size);
}

int BatchRolloutLanes() { return HWY_DYNAMIC_DISPATCH(LanesImpl)(); }

std::string BatchRolloutIsa() {
  std::string name = HWY_DYNAMIC_DISPATCH(IsaImpl)();
  for (char& ch : name) ch = static_cast<char>(std::tolower(static_cast<unsigned char>(ch)));
  // Highway calls AVX-512 "AVX3" (and AVX3_DL with the Ice Lake extensions).
  if (name.rfind("avx3", 0) == 0) return "avx512";
  return name;
}

}  // namespace kinetune::models
#endif  // HWY_ONCE
