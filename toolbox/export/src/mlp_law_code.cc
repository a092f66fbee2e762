// The paper's network as exported code, in the order of models/mlp_forward.cc.

#include <vector>

#include "kinetune/toolbox/export/control_law_code.h"

namespace kinetune::toolbox {

namespace {

// The bits of a double and back: through a union in C (C99 allows reading the member not last
// written), through std::memcpy in C++.
constexpr const char* kBitsC = R"(/* The bits of an IEEE 754 double, and the double of 64 bits. */
static unsigned long long kt_bits(double x) {
  union { double d; unsigned long long u; } v;
  v.d = x;
  return v.u;
}
static double kt_from_bits(unsigned long long u) {
  union { double d; unsigned long long u; } v;
  v.u = u;
  return v.d;
}
)";
constexpr const char* kBitsCpp = R"(/* The bits of an IEEE 754 double, and the double of 64 bits. */
inline unsigned long long kt_bits(double x) {
  unsigned long long u;
  std::memcpy(&u, &x, sizeof u);
  return u;
}
inline double kt_from_bits(unsigned long long u) {
  double x;
  std::memcpy(&x, &u, sizeof x);
  return x;
}
)";

// models/src/exp_kernel.h's ClampedExp, operation for operation. The clamp and the kernel are
// two functions, so that the loop over the kernel has no branch and compilers vectorise it.
constexpr const char* kExpKernel = R"(
/* The argument of kt_exp, clamped to [-700, 700] as the toolbox clamps it (NaN passes). */
@helper@double kt_clamp_exp_argument(double x) {
  x = x < -700.0 ? -700.0 : x;
  return x > 700.0 ? 700.0 : x;
}

/* exp(x) for x in [-700, 700], as the toolbox computes it (its exp kernel), so that the
   network's outputs have the design's bits: exp(x) = 2^k exp(r), k = round(x / ln 2),
   r = x - k ln 2 in [-ln2/2, ln2/2], exp(r) by its Taylor series to degree 13 in Estrin's
   scheme. ln 2 is split in a high part with trailing zero bits so that k ln2_hi is exact (Cody
   and Waite). Adding 1.5 * 2^52 rounds to an integer and leaves k in the low bits, from which
   the exponent field of 2^k is made. */
@helper@double kt_exp(double x) {
  const double round_to_integer = 6755399441055744.0; /* 1.5 * 2^52 */
  const double shifted = x * 1.4426950408889634 + round_to_integer; /* x / ln 2 */
  const double k = shifted - round_to_integer;
  const double r = (x - k * 0.693145751953125) - k * 1.42860682030941723212e-6;
  const double r2 = r * r;
  const double r4 = r2 * r2;
  const double r8 = r4 * r4;
@taylor@  const double s0 = q0 + r2 * q1;
  const double s1 = q2 + r2 * q3;
  const double s2 = q4 + r2 * q5;
  const double p = (s0 + r4 * s1) + r8 * (s2 + r4 * q6);
  const unsigned long long k_bits = kt_bits(shifted) - kt_bits(round_to_integer);
  return p * kt_from_bits((k_bits + 1023) << 52);
}
)";

// The kernel's pairs of Taylor terms, q0 = 1 + r and q_i = 1/(2i)! + r (1/(2i+1)!) for
// i = 1..6, each coefficient a division the compiler folds, as the toolbox writes them.
std::string TaylorPairs() {
  std::string out = "  const double q0 = 1.0 + r;\n";
  long long factorial = 2;  // (2i)!
  for (int i = 1; i <= 6; ++i) {
    const long long next = factorial * (2 * i + 1);  // (2i+1)!
    // 13! does not fit a 32-bit int: a floating literal keeps the division in double.
    const std::string odd = std::to_string(next) + (next > 2147483647LL ? ".0" : "");
    out += "  const double q" + std::to_string(i) + " = 1.0 / " + std::to_string(factorial) +
           " + r * (1.0 / " + odd + ");\n";
    factorial = next * (2 * i + 2);
  }
  return out;
}

// The sigmoids in double precision, on the kernel: the exponent -(d_j - B1[j]) clamped, then
// F in a loop of its own. @f@ is F of kt_exp(h[j]).
constexpr const char* kKernelActivation =
    R"(  /* h_j = F(d_j - B1[j]), F: @name@.
     First the exponent -(d_j - B1[j]), clamped, then the kernel, in a loop of its own. */
  for (j = 0; j < KT_NUM_HIDDEN; ++j) {
    h[j] = kt_clamp_exp_argument(kt_B1[j] - h[j]);
  }
  for (j = 0; j < KT_NUM_HIDDEN; ++j) {
    h[j] = @f@;
  }
)";

// tanh (std::tanh in the toolbox too), and every activation in single precision, on <math.h>.
constexpr const char* kLibmActivation = R"(/* F: @name@. */
@helper@kt_real kt_activation(kt_real x) {
  return @f@;
}
)";
constexpr const char* kLibmActivationLoop = R"(  /* h_j = F(d_j - B1[j]). */
  for (j = 0; j < KT_NUM_HIDDEN; ++j) {
    h[j] = kt_activation(h[j] - kt_B1[j]);
  }
)";

// The hidden layer: every node sums its products in input order, as the toolbox does; V is
// transposed so that the inner loop runs over the nodes.
constexpr const char* kHiddenLayer = R"(  kt_real h[KT_NUM_HIDDEN];
  kt_real sum0[4] = {@zero@, @zero@, @zero@, @zero@};
  kt_real sum1[4] = {@zero@, @zero@, @zero@, @zero@};
  kt_real out0, out1;
  int i, j;
  /* Hidden layer: d_j, each node summing its products in input order. */
  for (j = 0; j < KT_NUM_HIDDEN; ++j) {
    h[j] = kt_Vt[0][j] * in[0];
  }
  for (i = 1; i < KT_NUM_INPUTS; ++i) {
    for (j = 0; j < KT_NUM_HIDDEN; ++j) {
      h[j] += kt_Vt[i][j] * in[i];
    }
  }
)";

// The output layer in the order of the toolbox's vectorised pass (models/mlp_forward.cc).
constexpr const char* kOutputLayer =
    R"(  /* Output layer: node j joins partial sum j % 4, and the four are added as (0 + 1) +
     (2 + 3): the order of the toolbox's vectorised pass, so that the export rounds as the
     design's rollout did. */
  for (j = 0; j < KT_NUM_HIDDEN; ++j) {
    sum0[j % 4] += kt_W[0][j] * h[j];
    sum1[j % 4] += kt_W[1][j] * h[j];
  }
  out0 = ((sum0[0] + sum0[1]) + (sum0[2] + sum0[3])) - kt_B2[0];
  out1 = ((sum1[0] + sum1[1]) + (sum1[2] + sum1[3])) - kt_B2[1];
)";

// The activation's definitions and the statements that turn h[j] = d_j into
// h[j] = F(d_j - B1[j]). In double precision the sigmoids use the toolbox's exp kernel, as
// models/mlp_forward.cc does.
void AddActivation(models::Activation activation, const CodeDialect& d, ControlLawCode* law) {
  const bool sigmoid = activation != models::Activation::kTanh;
  const bool bipolar = activation == models::Activation::kBipolarSigmoid;
  const std::string name = bipolar   ? "the bipolar sigmoid 2 / (1 + exp(-x)) - 1 (eq. 24)"
                           : sigmoid ? "the logistic function 1 / (1 + exp(-x))"
                                     : "the hyperbolic tangent";
  // F of an exponential.
  const auto f = [&](const std::string& exp) {
    const std::string one = d.Real(1.0);
    return bipolar ? d.Real(2.0) + " / (" + one + " + " + exp + ") - " + one
                   : one + " / (" + one + " + " + exp + ")";
  };
  if (sigmoid && !d.IsFloat()) {
    law->definitions += d.Fill(std::string(d.IsCpp() ? kBitsCpp : kBitsC) + kExpKernel,
                               {{"taylor", TaylorPairs()}});
    law->body += d.Fill(kKernelActivation, {{"name", name}, {"f", f("kt_exp(h[j])")}});
    if (d.IsCpp()) law->headers = {"<cstring>"};
    return;
  }
  law->definitions +=
      d.Fill(kLibmActivation,
             {{"name", name}, {"f", sigmoid ? f(d.Math("exp") + "(-x)") : d.Math("tanh") + "(x)"}});
  law->body += kLibmActivationLoop;
}

}  // namespace

ControlLawCode LawCode(const MlpKind& structure, const models::DiffDriveParams& robot,
                       std::span<const double> weights, const CodeDialect& dialect) {
  const int m = structure.NumInputs();
  const int h = structure.hidden_size;
  const double* v = weights.data();  // V, h x m row-major
  const double* b1 = v + h * m;      // B1
  const double* w2 = b1 + h;         // W, 2 x h row-major
  const double* b2 = w2 + 2 * h;     // B2
  std::vector<double> v_transposed(static_cast<std::size_t>(h * m));
  for (int j = 0; j < h; ++j) {
    for (int i = 0; i < m; ++i) v_transposed[i * h + j] = v[j * m + i];
  }
  ControlLawCode law;
  law.description = {"mlp, the paper's network (eq. 23-26): " + std::to_string(m) + " inputs, " +
                         std::to_string(h) + " hidden nodes, activation " +
                         models::ToString(structure.activation),
                     InputsDescription(structure.inputs),
                     OutputDescription(structure.output, structure.wheel_speed_limit_mps)};
  law.definitions =
      dialect.Fill(R"(/* The network (eq. 23-26):
     d_j = sum_i V[j][i] in[i],  h_j = F(d_j - B1[j]),  out_o = sum_j W[o][j] h_j - B2[o].
   V is stored transposed (kt_Vt[i][j] = V[j][i]), so that the hidden layer's inner loop
   runs over the nodes, which compilers vectorise. */
enum { KT_NUM_INPUTS = @m@, KT_NUM_HIDDEN = @h@ };

)",
                   {{"m", std::to_string(m)}, {"h", std::to_string(h)}}) +
      dialect.Array(
          "V transposed: row i holds the weights of input in[i], column j feeds hidden "
          "node j.",
          "kt_Vt", {"KT_NUM_INPUTS", "KT_NUM_HIDDEN"}, v_transposed.data(), m, h, "input") +
      "\n" +
      dialect.Array("B1: the hidden nodes' biases (subtracted).", "kt_B1", {"KT_NUM_HIDDEN"}, b1, 0,
                    h) +
      "\n" +
      dialect.Array("W: the output weights; row o is output o, column j is hidden node j.", "kt_W",
                    {"2", "KT_NUM_HIDDEN"}, w2, 2, h, "output") +
      "\n" + dialect.Array("B2: the outputs' biases (subtracted).", "kt_B2", {"2"}, b2, 0, 2) +
      "\n";
  law.body = InputVectorCode(structure.inputs, dialect, &law) +
             dialect.Fill(kHiddenLayer, {{"zero", dialect.Real(0)}});
  AddActivation(structure.activation, dialect, &law);
  law.body += kOutputLayer;
  law.body += OutputStageCode(structure.output, robot, structure.wheel_speed_limit_mps, dialect,
                              &law);
  return law;
}

}  // namespace kinetune::toolbox
