// The closed loop's step as far as it is the same arithmetic in every execution of the loop
// (no include guard, on purpose: see loop_step.h, which includes it into kinetune::models for
// plain scalars and Jets, and models/src/batch_rollout.cc, which includes it once per SIMD
// instruction set into that target's namespace, where Highway's vectors have their operators).
// Everything here is written with +, - and * on one scalar type V (double, ceres::Jet, a
// Highway vector of lanes), so each execution computes the same operations in the same order,
// and a lane gets the single rollout's bits. What differs by the representation of a number is
// passed in: the angle wrap (`wrap`), cos and sin of the heading (computed by the caller, whose
// libm-exact lane version is its own). The calls between these functions are written
// `(Name)(...)`, which turns off argument-dependent lookup: in a target's namespace it would
// also find kinetune::models' copy (Pose lives there), compiled without the target's vectors.

/// The errors of step k seen from a pose (eq. 21-22): to the reference sample chased and, when
/// the controller reads it, to the sample PreviewSteps() ahead, each as a global error
/// (r - pose, heading wrapped) and in the pose's frame. Seen from the pose the controller knows
/// (the measured one on a noisy robot), `robot` and `ahead_robot` are its error inputs.
template <typename V>
struct SeenErrors {
  Pose<V> global;        ///< e = r - pose, heading wrapped
  Pose<V> robot;         ///< Rot(theta) e: em[k] (ex, ey, eth)
  Pose<V> ahead_global;  ///< r_ahead - pose (zero when the sample ahead is not read)
  Pose<V> ahead_robot;   ///< Rot(theta) (r_ahead - pose): ex_ahead, ey_ahead, eth_ahead
};

/// The global error to `reference` seen from `pose`, and the same in the pose's frame
/// (cos_theta, sin_theta of its heading): GlobalError and ToRobotFrame (tracking_error.h).
template <typename V, typename R, typename Wrap>
inline void ErrorsFrom(const Pose<V>& pose, const V& cos_theta, const V& sin_theta,
                       const Pose<R>& reference, const Wrap& wrap, Pose<V>* global,
                       Pose<V>* robot) {
  global->x = reference.x - pose.x;
  global->y = reference.y - pose.y;
  global->theta = wrap(reference.theta - pose.theta);
  robot->x = cos_theta * global->x + sin_theta * global->y;
  robot->y = cos_theta * global->y - sin_theta * global->x;
  robot->theta = global->theta;
}

/// SeenErrors of `pose` (heading cos, sin) to `chased`, and to `*ahead` unless it is null.
template <typename V, typename R, typename Wrap>
inline SeenErrors<V> SeeFrom(const Pose<V>& pose, const V& cos_theta, const V& sin_theta,
                             const Pose<R>& chased, const Pose<R>* ahead, const Wrap& wrap) {
  SeenErrors<V> seen;
  (ErrorsFrom)(pose, cos_theta, sin_theta, chased, wrap, &seen.global, &seen.robot);
  if (ahead != nullptr) {
    (ErrorsFrom)(pose, cos_theta, sin_theta, *ahead, wrap, &seen.ahead_global, &seen.ahead_robot);
  }
  return seen;
}

/// The controller's signals of step k in ControllerSignal's order, from what the loop keeps:
/// em[k], em[k-1], the wheel speeds commanded at k-1, the error ahead, the reference's twists.
/// The one list a controller's inputs are picked from, in every execution.
template <typename V, typename R>
inline std::array<V, kNumControllerSignals> SignalArray(const Pose<V>& error,
                                                        const Pose<V>& previous_error,
                                                        const WheelSpeeds<V>& previous_wheels,
                                                        const Pose<V>& error_ahead,
                                                        const Twist<R>& reference,
                                                        const Twist<R>& reference_ahead) {
  static_assert(kNumControllerSignals == 15, "a new signal belongs in this list");
  return {error.x,
          error.y,
          error.theta,
          previous_error.x,
          previous_error.y,
          previous_error.theta,
          previous_wheels.right,
          previous_wheels.left,
          error_ahead.x,
          error_ahead.y,
          error_ahead.theta,
          static_cast<V>(reference.v),
          static_cast<V>(reference.omega),
          static_cast<V>(reference_ahead.v),
          static_cast<V>(reference_ahead.omega)};
}
