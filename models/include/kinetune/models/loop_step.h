#pragma once
// The closed loop's step written once (loop_step-inl.h) for plain scalars and Jets: the single
// rollout (closed_loop.h), its receding horizon's predictor, the derivative passes' forward
// sweep, the controllers' output stage, the actuators and the integrators run these; the
// batched rollout's SIMD lanes run the same source compiled for vectors.

#include <array>
#include <type_traits>

#include "kinetune/models/controller.h"
#include "kinetune/models/pose.h"
#include "kinetune/models/tracking_error.h"

namespace kinetune::models {

/// The step's choice by value on plain scalars and Jets: a branch (lanes have their own).
template <typename T>
inline T Select(bool condition, const T& if_true, const T& if_false) {
  return condition ? if_true : if_false;
}

#include "kinetune/models/loop_step-inl.h"  // IWYU pragma: export

/// The angle wrap of the scalar executions (tracking_error.h's WrapAngle).
struct ScalarWrap {
  template <typename T>
  T operator()(const T& angle) const {
    return WrapAngle(angle);
  }
};

/// The signals of a controller's input, in ControllerSignal's order.
template <typename T>
std::array<T, kNumControllerSignals> SignalArrayOf(const ControllerInput<T>& in) {
  return SignalArray(in.error, in.previous_error, in.previous_wheels, in.error_ahead,
                     in.reference_twist, in.reference_twist_ahead);
}

}  // namespace kinetune::models
