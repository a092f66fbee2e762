#pragma once
// One interface for every kinematic controller the closed loop can run. A controller is a
// pure function of its parameter vector (the decision vector solvers tune) and of what the
// robot knows at step k; the loop keeps the state (previous error and wheel speeds).

#include <optional>
#include <span>
#include <string_view>
#include <vector>

#include "kinetune/models/pose.h"

namespace kinetune::models {

class ControllerDerivatives;  // controller_derivatives.h
struct MlpStructure;          // mlp_structure.h
struct DiffDriveParams;       // diff_drive.h

/// A law the batched rollout's SIMD kernel can run in lanes (its source written once on one
/// scalar type, as kanayama_law-inl.h is), offered by a controller through
/// Controller::LanesLaw() so that a composite (a residual policy) can offer it in its lanes.
struct LaneLaw {
  enum class Kind { kKanayama } kind;  ///< the law's source the kernel includes
  const DiffDriveParams* robot;        ///< the robot it turns its twist into wheel speeds for
  int num_parameters;                  ///< its gains, first in the decision vector
};

/// What the batched rollout's SIMD kernel (batch_rollout.h) runs of a controller whose step is
/// a network: the network, and the robot its output stage turns a twist into wheel speeds
/// for; with a `law`, the network's wheel speeds are added to the law's and the sum saturated
/// at `sum_limit_mps` (0: none), the law's gains first in the decision vector. A controller
/// offers it through Controller::Lanes(); the kernel never asks for a type.
struct LaneNetwork {
  const MlpStructure* structure;
  const DiffDriveParams* robot;
  std::optional<LaneLaw> law{};
  double sum_limit_mps = 0.0;
};

/// What a controller can read at step k, by what it measures (also the names of a
/// configurable controller's inputs). The values index ControllerSignals.
enum class ControllerSignal {
  kErrorX = 0,          ///< "ex": exm[k]
  kErrorY,              ///< "ey": eym[k]
  kErrorTheta,          ///< "eth": ethm[k]
  kPreviousErrorX,      ///< "ex_prev": exm[k-1]
  kPreviousErrorY,      ///< "ey_prev": eym[k-1]
  kPreviousErrorTheta,  ///< "eth_prev": ethm[k-1]
  kPreviousWheelRight,  ///< "vr_prev": VR[k-1]
  kPreviousWheelLeft,   ///< "vl_prev": VL[k-1]
  /// "ex_ahead", "ey_ahead", "eth_ahead": the robot-frame error (eq. 21-22, of the pose the
  /// controller knows, in its frame) to the reference sample PreviewSteps() beyond the chased
  /// one (the last sample near the end): where the path goes next, seen from the robot.
  kErrorAheadX,
  kErrorAheadY,
  kErrorAheadTheta,
  kReferenceSpeed,      ///< "v_ref": feedforward linear speed of the reference
  kReferenceTurnRate,   ///< "w_ref": feedforward angular speed of the reference
  /// "v_ref_ahead", "w_ref_ahead": the reference's twist PreviewSteps() samples beyond the one
  /// chased (the last sample near the end), so that the controller can anticipate a turn.
  kReferenceSpeedAhead,
  kReferenceTurnRateAhead,
};
inline constexpr int kNumControllerSignals = 15;

/// What a configurable controller's two outputs are.
enum class ControllerOutput {
  kWheelSpeeds,  ///< "wheel_speeds": the two outputs are (VR, VL) (eq. 25-26)
  kTwist,        ///< "twist": the outputs are (V, Omega), turned into wheel speeds by the robot
  /// "feedforward_twist": the outputs are a correction to the reference's own twist,
  /// (V, Omega) = (v_ref + out0, w_ref + out1): the feedforward drives the path and the
  /// controller supplies only the feedback, so a zero output tracks an error-free robot.
  kFeedforwardTwist,
};
/// Whether the two outputs are (or correct) a twist rather than the wheel speeds.
inline constexpr bool IsTwistOutput(ControllerOutput output) {
  return output != ControllerOutput::kWheelSpeeds;
}
/// The first signals, which depend on the parameters through the loop's state; the reference
/// twist does not.
inline constexpr int kNumStateSignals = 11;

/// What a controller sees at step k.
template <typename T>
struct ControllerInput {
  Pose<T> error;                   ///< robot-frame tracking error em[k] (eq. 22)
  Pose<T> previous_error;          ///< em[k-1]; equals em[0] at k = 0
  Pose<T> error_ahead;  ///< the robot-frame error to the sample PreviewSteps() ahead, if read
  WheelSpeeds<T> previous_wheels;  ///< wheel speeds applied at k-1; zero at k = 0
  Twist<double> reference_twist;   ///< feedforward twist of the reference being chased
  Twist<double> reference_twist_ahead;  ///< the reference's twist PreviewSteps() samples later
};

/// The reference sample a controller previews: `preview` samples beyond the chased one, the
/// last sample when that lies beyond the reference's end.
inline int PreviewIndex(int chased, int preview, int num_samples) {
  return chased + preview < num_samples ? chased + preview : num_samples - 1;
}

/// A box on the parameter vector: the default search space offered to solvers.
struct ParameterBox {
  std::vector<double> lower;
  std::vector<double> upper;
};

template <typename T>
class Controller {
 public:
  virtual ~Controller() = default;

  virtual std::string_view Name() const = 0;
  virtual int NumParameters() const = 0;
  virtual ParameterBox DefaultBox() const = 0;

  /// Entries of scratch (at most kMaxWorkspace) that Prepare fills once per rollout; 0 when
  /// the controller computes straight from its parameters.
  virtual int WorkspaceSize() const { return 0; }
  /// Rearranges `params` into `workspace` (WorkspaceSize() entries) before a rollout's first
  /// step, e.g. into the layout the vectorised forward pass reads.
  virtual void Prepare(std::span<const T> /*params*/, std::span<T> /*workspace*/) const {}

  /// Wheel speeds at step k. params.size() == NumParameters() is the caller's contract;
  /// `workspace` is what Prepare made of the same params (empty when WorkspaceSize() is 0).
  virtual WheelSpeeds<T> Compute(std::span<const T> params, std::span<const T> workspace,
                                 const ControllerInput<T>& input) const = 0;

  /// How many samples beyond the chased one the *_ahead signals look; 0 when none is read.
  virtual int PreviewSteps() const { return 0; }
  /// Whether it reads the error to the sample ahead (ex_ahead, ey_ahead, eth_ahead): the loop
  /// computes input.error_ahead only then.
  virtual bool ReadsErrorAhead() const { return false; }

  /// The exact derivatives of Compute at one step (controller_derivatives.h), for T = double;
  /// nullptr when the controller has none (then a problem over it has no gradient).
  virtual const ControllerDerivatives* Derivatives() const { return nullptr; }

  /// The network the batched rollout runs this controller's steps as, in SIMD lanes with the
  /// single rollout's bits (T = double); nullopt when it has none (its rollouts in a batch
  /// then run one at a time, with the same bits). Valid while the controller lives.
  virtual std::optional<LaneNetwork> Lanes() const { return std::nullopt; }
  /// The law the kernel runs this controller's step as, inside a composite's lanes (T =
  /// double); nullopt when it has none.
  virtual std::optional<LaneLaw> LanesLaw() const { return std::nullopt; }

  /// Bound on WorkspaceSize(), so that a rollout keeps its workspace on the stack.
  static constexpr int kMaxWorkspace = 5120;
};

}  // namespace kinetune::models
