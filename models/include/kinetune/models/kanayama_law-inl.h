// Kanayama's law (kanayama_controller.h) written once on one scalar type V, as the loop's step
// is (loop_step-inl.h, whose conventions hold here; no include guard, on purpose):
// kanayama_controller.h includes it into kinetune::models, where the controller's Compute and
// its derivatives' Forward run it on double and Jets, and models/src/batch_rollout.cc once per
// SIMD instruction set, where the lanes of a residual policy over the law run it on vectors.

/// The wheel speeds of Kanayama's law for the gains (kx, ky, kth), the robot-frame error em
/// with cos and sin of its heading, the reference's twist and half the axle length.
template <typename V, typename R, typename A>
inline WheelSpeeds<V> KanayamaLawOf(const V& kx, const V& ky, const V& kth, const Pose<V>& em,
                                    const V& cos_eth, const V& sin_eth,
                                    const Twist<R>& reference, const A& half_axle) {
  const V speed = reference.v * cos_eth + kx * em.x;
  const V turn_rate = reference.omega + reference.v * (ky * em.y + kth * sin_eth);
  const V half_turn = turn_rate * half_axle;
  return {speed + half_turn, speed - half_turn};
}
