#pragma once
// Plain value types of the planar robot, templated on the scalar so that automatic
// differentiation types (ceres::Jet) can flow through the whole closed loop.

namespace kinetune::models {

/// Planar pose (x, y in metres, heading theta in radians). Robot headings are integrated,
/// never wrapped (paper-preset section 1).
template <typename T>
struct Pose {
  T x{};
  T y{};
  T theta{};
};

/// Body twist of a unicycle: linear speed V (m/s) and angular speed Omega (rad/s).
template <typename T>
struct Twist {
  T v{};
  T omega{};
};

/// Linear speeds of the right and left wheel contact points (m/s).
template <typename T>
struct WheelSpeeds {
  T right{};
  T left{};
};

}  // namespace kinetune::models
