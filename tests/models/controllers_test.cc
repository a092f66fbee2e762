#include <cmath>
#include <numeric>
#include <random>

#include <gtest/gtest.h>

#include "kinetune/models/kanayama_controller.h"
#include "kinetune/models/linear_controller.h"
#include "kinetune/models/mlp_controller.h"

namespace kinetune::models {
namespace {

// A network small enough to compute by hand: inputs (ex, ey), 2 hidden nodes.
MlpStructure TinyStructure() {
  MlpStructure s;
  s.inputs = {MlpInput::kErrorX, MlpInput::kErrorY};
  s.hidden_size = 2;
  return s;
}

double BipolarSigmoid(double d) { return 2.0 / (1.0 + std::exp(-d)) - 1.0; }

TEST(MlpStructure, PaperPresetHas189Weights) {
  const MlpStructure s;
  EXPECT_EQ(s.NumInputs(), 8);
  EXPECT_EQ(s.hidden_size, 17);
  EXPECT_EQ(s.NumParameters(), 189);
}

TEST(MlpController, ForwardPassByHand) {
  // Layout: V (2x2 row-major) | B1 (2) | W (2x2 row-major) | B2 (2).
  const std::vector<double> w = {0.5, -1.0, 0.25, 2.0,   // V
                                 0.1, -0.2,              // B1
                                 1.0, 0.5, -0.5, 2.0,    // W
                                 0.05, -0.1};            // B2
  const MlpController<double> mlp(TinyStructure(), DiffDriveParams{});
  ControllerInput<double> in;
  in.error = {0.3, -0.4, 0.0};
  const double h0 = BipolarSigmoid(0.5 * 0.3 - 1.0 * -0.4 - 0.1);
  const double h1 = BipolarSigmoid(0.25 * 0.3 + 2.0 * -0.4 + 0.2);
  const WheelSpeeds<double> out = mlp.Compute(w, {}, in);
  EXPECT_NEAR(out.right, 1.0 * h0 + 0.5 * h1 - 0.05, 1e-15);
  EXPECT_NEAR(out.left, -0.5 * h0 + 2.0 * h1 + 0.1, 1e-15);
}

TEST(MlpController, PaperInputsAreWiredInThePapersOrder) {
  // One hidden node that sees only input i (V[0][i] = 1, identity-ish through the sigmoid),
  // W[0][0] = 1: VR = F(in_i). Checks that input i is what the preset says.
  MlpStructure s;
  s.hidden_size = 1;
  ControllerInput<double> in;
  in.error = {0.11, 0.12, 0.13};
  in.previous_error = {0.21, 0.22, 0.23};
  in.previous_wheels = {0.31, 0.32};
  const double expected[8] = {0.11, 0.12, 0.13, 0.21, 0.22, 0.23, 0.31, 0.32};
  const MlpController<double> mlp(s, DiffDriveParams{});
  for (int i = 0; i < 8; ++i) {
    std::vector<double> w(s.NumParameters(), 0.0);
    w[i] = 1.0;       // V[0][i]
    w[8 + 1] = 1.0;   // W[0][0] (after V (8) and B1 (1))
    // 4e-16: the vector exp is within 2 ulp of std::exp, and 2 / (1 + e) - 1 turns an ulp of
    // e (<= 2.2e-16) into at most 1.1e-16 of output, plus one rounding of each result.
    EXPECT_NEAR(mlp.Compute(w, {}, in).right, BipolarSigmoid(expected[i]), 4e-16) << i;
  }
}

TEST(MlpController, LayoutRoundTripAndPlacement) {
  const MlpStructure s;
  std::vector<double> flat(s.NumParameters());
  std::iota(flat.begin(), flat.end(), 0.0);
  const MlpWeights w = UnpackMlpWeights(s, flat);
  EXPECT_EQ(w.input_weights(0, 1), 1.0);    // V row-major
  EXPECT_EQ(w.input_weights(1, 0), 8.0);
  EXPECT_EQ(w.hidden_bias(0), 136.0);       // after 17 x 8
  EXPECT_EQ(w.output_weights(0, 0), 153.0);
  EXPECT_EQ(w.output_weights(1, 0), 170.0);
  EXPECT_EQ(w.output_bias(1), 188.0);
  EXPECT_EQ(PackMlpWeights(w), flat);
  EXPECT_THROW(UnpackMlpWeights(s, std::vector<double>(188)), std::invalid_argument);
}

// The double path batches the sigmoids through Eigen's vectorised exp; the generic path
// calls the scalar exp per node. Both must agree to rounding on the preset network.
TEST(MlpController, BatchedDoublePathMatchesScalarPath) {
  const MlpStructure s;
  const MlpController<double> fast(s, DiffDriveParams{});
  const MlpController<long double> reference(s, DiffDriveParams{});
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> u(-1, 1);
  for (int trial = 0; trial < 50; ++trial) {
    std::vector<double> w(s.NumParameters());
    for (auto& x : w) x = u(rng) * 3;
    std::vector<long double> wl(w.begin(), w.end());
    ControllerInput<double> in;
    in.error = {u(rng), u(rng), u(rng)};
    in.previous_error = {u(rng), u(rng), u(rng)};
    in.previous_wheels = {u(rng), u(rng)};
    ControllerInput<long double> inl;
    inl.error = {in.error.x, in.error.y, in.error.theta};
    inl.previous_error = {in.previous_error.x, in.previous_error.y, in.previous_error.theta};
    inl.previous_wheels = {in.previous_wheels.right, in.previous_wheels.left};
    const auto a = fast.Compute(w, {}, in);
    const auto b = reference.Compute(wl, {}, inl);
    EXPECT_NEAR(a.right, static_cast<double>(b.right), 2e-15 * (1 + std::abs(a.right)));
    EXPECT_NEAR(a.left, static_cast<double>(b.left), 2e-15 * (1 + std::abs(a.left)));
  }
}

TEST(MlpController, ActivationsAgreeBetweenBatchedAndScalar) {
  for (Activation act : {Activation::kBipolarSigmoid, Activation::kTanh, Activation::kLogistic}) {
    std::vector<double> d;
    for (double x = -40; x <= 40; x += 0.173) d.push_back(x);
    std::vector<double> batched = d;
    ActivateInPlace(act, batched.data(), static_cast<int>(batched.size()));
    for (std::size_t i = 0; i < d.size(); ++i) {
      // Both within 2 ulp of exp(-d) = e; 2 / (1 + e) has slope 2e / (1 + e)^2 <= 1/2 in
      // relative terms, so the results differ by at most ~2 ulp of e plus roundings: 6e-16.
      EXPECT_NEAR(batched[i], Activate(act, d[i]), 6e-16) << ToString(act) << " " << d[i];
    }
  }
  EXPECT_DOUBLE_EQ(Activate(Activation::kBipolarSigmoid, 0.7), std::tanh(0.35));
}

TEST(MlpController, TwistOutputAndSaturation) {
  MlpStructure s = TinyStructure();
  s.output = MlpOutput::kTwist;
  s.wheel_speed_limit_mps = 0.2;
  const MlpController<double> mlp(s, DiffDriveParams{});
  // Biases only: outputs are -B2 = (V, Omega) = (0.3, 1.0) -> wheels (0.48, 0.12) -> clamp.
  std::vector<double> w(s.NumParameters(), 0.0);
  w[w.size() - 2] = -0.3;
  w[w.size() - 1] = -1.0;
  const WheelSpeeds<double> out = mlp.Compute(w, {}, ControllerInput<double>{});
  EXPECT_DOUBLE_EQ(out.right, 0.2);
  EXPECT_NEAR(out.left, 0.3 - 0.18, 1e-15);
}

TEST(MlpStructure, InvalidStructuresNameTheField) {
  std::string error;
  MlpStructure s;
  s.hidden_size = 0;
  EXPECT_FALSE(s.IsValid(&error));
  EXPECT_EQ(error, "controller.hidden_size = 0; must be an integer between 1 and 256");
  s = MlpStructure{};
  s.inputs = {MlpInput::kErrorX, MlpInput::kErrorX};
  EXPECT_FALSE(s.IsValid(&error));
  EXPECT_EQ(error, "controller.inputs lists \"ex\" twice; each input may appear once");
  s = MlpStructure{};
  s.wheel_speed_limit_mps = -1;
  EXPECT_FALSE(s.IsValid(&error));
  EXPECT_NE(error.find("controller.wheel_speed_limit_mps = -1"), std::string::npos);
  EXPECT_THROW(MlpInputFromString("exm"), std::invalid_argument);
  s = MlpStructure{};
  s.input_scales = {1, 2};
  EXPECT_FALSE(s.IsValid(&error));
  EXPECT_EQ(error, "controller.input_scales (count) = 2; must be one per input (8)");
  s.input_scales = std::vector<double>(8, 1.0);
  s.input_scales[3] = 0;
  EXPECT_FALSE(s.IsValid(&error));
  EXPECT_EQ(error, "controller.input_scales[] = 0; must be a finite number > 0");
}

TEST(MlpController, InputScalesWidenOnlyTheBoxOfTheirInputsWeights) {
  MlpStructure s = TinyStructure();  // V (2 x 2), B1 (2), W (2 x 2), B2 (2)
  s.weight_bound = 3;
  s.input_scales = {1.0, 10.0};
  const DiffDriveParams robot;
  const ParameterBox box = MlpController<double>(s, robot).DefaultBox();
  const std::vector<double> upper = {3, 30, 3, 30, 3, 3, 3, 3, 3, 3, 3, 3};
  EXPECT_EQ(box.upper, upper);
  for (std::size_t i = 0; i < upper.size(); ++i) EXPECT_EQ(box.lower[i], -upper[i]) << i;
  // The forward pass is untouched: the same weights give the same wheel speeds.
  const std::vector<double> w = {0.1, -0.2, 0.3, 0.05, 0.02, -0.01, 0.4, -0.3, 0.2, 0.1, 0.0, 0.1};
  ControllerInput<double> in;
  in.error = {0.2, -0.1, 0.3};
  MlpStructure plain = s;
  plain.input_scales.clear();
  const WheelSpeeds<double> a = MlpController<double>(s, robot).Compute(w, {}, in);
  const WheelSpeeds<double> b = MlpController<double>(plain, robot).Compute(w, {}, in);
  EXPECT_EQ(a.right, b.right);
  EXPECT_EQ(a.left, b.left);

  LinearStructure l;
  l.inputs = {MlpInput::kErrorX, MlpInput::kReferenceSpeed, MlpInput::kErrorY};
  l.gain_bound = 2;
  l.input_scales = {1.0, 5.0, 0.5};
  const ParameterBox lbox = LinearController<double>(l, robot).DefaultBox();
  EXPECT_EQ(lbox.upper, (std::vector<double>{2, 10, 1, 2, 10, 1, 2, 2}));  // K row-major, b
}

TEST(KanayamaController, LawByHand) {
  const DiffDriveParams robot;
  const KanayamaController<double> law(robot);
  ControllerInput<double> in;
  in.error = {0.2, -0.1, 0.3};
  in.reference_twist = {0.1, 0.1};
  const std::vector<double> gains = {2.0, 5.0, 3.0};
  const double v = 0.1 * std::cos(0.3) + 2.0 * 0.2;
  const double w = 0.1 + 0.1 * (5.0 * -0.1 + 3.0 * std::sin(0.3));
  const WheelSpeeds<double> out = law.Compute(gains, {}, in);
  EXPECT_NEAR(out.right, v + w * 0.18, 1e-15);
  EXPECT_NEAR(out.left, v - w * 0.18, 1e-15);
  EXPECT_EQ(law.NumParameters(), 3);
  EXPECT_EQ(law.DefaultBox().upper, std::vector<double>(3, 10.0));
}

TEST(KanayamaController, ZeroErrorGivesTheFeedforward) {
  const KanayamaController<double> law(DiffDriveParams{});
  ControllerInput<double> in;
  in.reference_twist = {0.3, -0.2};
  const Twist<double> twist = ToTwist(law.Compute(std::vector<double>{1, 1, 1}, {}, in),
                                      DiffDriveParams{});
  EXPECT_NEAR(twist.v, 0.3, 1e-15);
  EXPECT_NEAR(twist.omega, -0.2, 1e-15);
}

}  // namespace
}  // namespace kinetune::models

namespace kinetune::models {
namespace {

// The vector kernel against libm's correctly rounded (to < 1 ulp) exp over the whole range.
// (ex, eth, v_ref) -> wheel speeds: K = [[1, 2, 3], [-1, 0.5, 4]], b = (0.25, -0.5).
LinearStructure TinyLinear() {
  LinearStructure s;
  s.inputs = {MlpInput::kErrorX, MlpInput::kErrorTheta, MlpInput::kReferenceSpeed};
  return s;
}

ControllerInput<double> TinyLinearInput() {
  ControllerInput<double> in;
  in.error = {0.1, -0.7, 0.2};
  in.previous_error = {9, 9, 9};  // not an input: must not matter
  in.reference_twist = {0.3, 5.0};
  return in;
}

TEST(LinearController, LawByHand) {
  const LinearController<double> c(TinyLinear(), DiffDriveParams{});
  EXPECT_EQ(c.NumParameters(), 8);
  const std::vector<double> w = {1, 2, 3, -1, 0.5, 4, 0.25, -0.5};
  const WheelSpeeds<double> u = c.Compute(w, {}, TinyLinearInput());
  EXPECT_DOUBLE_EQ(u.right, 1 * 0.1 + 2 * 0.2 + 3 * 0.3 + 0.25);  // 1.65
  EXPECT_DOUBLE_EQ(u.left, -1 * 0.1 + 0.5 * 0.2 + 4 * 0.3 - 0.5);  // 0.7
}

TEST(LinearController, TwistOutputAndSaturation) {
  LinearStructure s = TinyLinear();
  s.output = ControllerOutput::kTwist;
  const DiffDriveParams robot{0.4, 0.05};
  const std::vector<double> w = {1, 2, 3, -1, 0.5, 4, 0.25, -0.5};
  const WheelSpeeds<double> free =
      LinearController<double>(s, robot).Compute(w, {}, TinyLinearInput());
  // V = 1.65, Omega = 0.7: VR = V + Omega L / 2, VL = V - Omega L / 2.
  EXPECT_DOUBLE_EQ(free.right, 1.65 + 0.7 * 0.2);
  EXPECT_DOUBLE_EQ(free.left, 1.65 - 0.7 * 0.2);
  s.wheel_speed_limit_mps = 1.6;
  const WheelSpeeds<double> clamped =
      LinearController<double>(s, robot).Compute(w, {}, TinyLinearInput());
  EXPECT_EQ(clamped.right, 1.6);
  EXPECT_DOUBLE_EQ(clamped.left, 1.65 - 0.7 * 0.2);
}

TEST(LinearController, DerivativesForwardIsTheLawItself) {
  const LinearController<double> c(TinyLinear(), DiffDriveParams{});
  const std::vector<double> w = {1, 2, 3, -1, 0.5, 4, 0.25, -0.5};
  ASSERT_NE(c.Derivatives(), nullptr);
  std::vector<double> tape(c.Derivatives()->TapeSize());
  const WheelSpeeds<double> u =
      c.Derivatives()->Forward(w, SignalsOf(TinyLinearInput()), tape.data());
  const WheelSpeeds<double> expected = c.Compute(w, {}, TinyLinearInput());
  EXPECT_EQ(u.right, expected.right);
  EXPECT_EQ(u.left, expected.left);
}

TEST(LinearStructure, InvalidStructuresNameTheField) {
  std::string error;
  LinearStructure s;
  s.inputs.clear();
  EXPECT_FALSE(s.IsValid(&error));
  EXPECT_NE(error.find("controller.inputs"), std::string::npos) << error;
  s = LinearStructure{};
  s.inputs.push_back(MlpInput::kErrorX);
  EXPECT_FALSE(s.IsValid(&error));
  EXPECT_NE(error.find("twice"), std::string::npos) << error;
  s = LinearStructure{};
  s.wheel_speed_limit_mps = -1;
  EXPECT_FALSE(s.IsValid(&error));
  EXPECT_NE(error.find("controller.wheel_speed_limit_mps"), std::string::npos) << error;
  s = LinearStructure{};
  s.gain_bound = 0;
  EXPECT_FALSE(s.IsValid(&error));
  EXPECT_NE(error.find("controller.gain_bound"), std::string::npos) << error;
  EXPECT_THROW(LinearController<double>(s, DiffDriveParams{}), std::invalid_argument);
}

TEST(VectorSigmoid, ExpWithinTwoUlpOfStdExp) {
  std::vector<double> x;
  for (double v = -700; v <= 700; v += 0.0137) x.push_back(v);
  for (double v = -1; v <= 1; v += 1e-4) x.push_back(v);
  std::vector<double> y = x;
  ExpInPlace(y.data(), static_cast<int>(y.size()));
  for (std::size_t i = 0; i < x.size(); ++i) {
    const double expected = std::exp(x[i]);
    const double ulp = std::nextafter(expected, INFINITY) - expected;
    ASSERT_LE(std::abs(y[i] - expected), 2 * ulp) << x[i];
  }
}

TEST(VectorSigmoid, SaturationAndNaN) {
  double d[6] = {-1e308, -40.0, 40.0, 1e308, std::nan(""), 0.0};
  BipolarSigmoidInPlace(d, 6);
  EXPECT_EQ(d[0], -1.0);
  EXPECT_EQ(d[1], -1.0);  // as 2 / (1 + exp(40)) - 1 rounds
  EXPECT_EQ(d[2], 1.0);
  EXPECT_EQ(d[3], 1.0);
  EXPECT_TRUE(std::isnan(d[4]));
  EXPECT_EQ(d[5], 0.0);
  double l[2] = {0.0, std::nan("")};
  LogisticInPlace(l, 2);
  EXPECT_EQ(l[0], 0.5);
  EXPECT_TRUE(std::isnan(l[1]));
}

}  // namespace
}  // namespace kinetune::models
