#include "kinetune/toolbox/problem/tracking_problem.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

#include "kinetune/toolbox/config/loop_builder.h"
#include "kinetune/toolbox/problem/tracking_metrics.h"

namespace kinetune::toolbox {

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

// The calling thread's scratch memory for the derivative passes: grown once, then reused.
DerivativeWorkspace& ThreadWorkspace() {
  thread_local DerivativeWorkspace workspace;
  return workspace;
}

bool AllFinite(std::span<const double> x) {
  return std::all_of(x.begin(), x.end(), [](double v) { return std::isfinite(v); });
}

const models::LoopPerturbation* PerturbationOf(const TrackingCase& c) {
  return c.perturbation ? &c.perturbation->loop : nullptr;
}

}  // namespace

TrackingProblem::TrackingProblem(std::vector<TrackingCase> cases, TrackingProblemOptions options,
                                 std::string name)
    : cases_(std::move(cases)), name_(std::move(name)), options_(options) {
  if (cases_.empty()) throw std::invalid_argument("TrackingProblem: needs at least one case");
  dimension_ = cases_.front().loop->NumParameters();
  for (const auto& c : cases_) {
    if (!c.loop) throw std::invalid_argument("TrackingProblem: case '" + c.name + "' has no loop");
    if (c.loop->NumParameters() != dimension_) {
      throw std::invalid_argument("TrackingProblem: case '" + c.name + "' has " +
                                  std::to_string(c.loop->NumParameters()) +
                                  " controller parameters; the first case has " +
                                  std::to_string(dimension_));
    }
    if (!(c.weight > 0) || !std::isfinite(c.weight)) {
      throw std::invalid_argument("TrackingProblem: case '" + c.name +
                                  "' weight must be a finite number > 0");
    }
    total_weight_ += c.weight;
    std::string why;
    if (c.perturbation && !c.perturbation->loop.IsValid(c.loop->timing().horizon, &why)) {
      throw std::invalid_argument("TrackingProblem: case '" + c.name + "': " + why);
    }
  }
  if (!(options_.wheel_speed_constraint_mps >= 0) ||
      !std::isfinite(options_.wheel_speed_constraint_mps)) {
    throw std::invalid_argument(
        "TrackingProblemOptions::wheel_speed_constraint_mps must be a finite number >= 0");
  }
  if (!(options_.wheel_acceleration_constraint_mps2 >= 0) ||
      !std::isfinite(options_.wheel_acceleration_constraint_mps2)) {
    throw std::invalid_argument(
        "TrackingProblemOptions::wheel_acceleration_constraint_mps2 must be a finite number >= 0");
  }
  for (const auto& c : cases_) {
    for (double w : {c.terms.control_effort_weight, c.terms.wheel_rate_weight}) {
      if (!(w >= 0) || !std::isfinite(w)) {
        throw std::invalid_argument("TrackingProblem: case '" + c.name +
                                    "' objective term weights must be finite numbers >= 0");
      }
    }
  }
  const bool constrained = options_.wheel_speed_constraint_mps > 0 ||
                           options_.wheel_acceleration_constraint_mps2 > 0;
  derivatives_supported_ = true;
  for (const auto& c : cases_) {
    try {
      derivatives_.push_back(
          std::make_shared<const RolloutDerivatives>(c.loop, c.terms, c.perturbation));
    } catch (const std::invalid_argument& e) {
      // Not an error of the problem: it still evaluates, only without derivatives.
      derivatives_supported_ = false;
      unsupported_reason_ = "case '" + c.name + "': " + e.what();
      derivatives_.clear();
      break;
    }
    num_residuals_ += derivatives_.back()->NumResiduals();
    if (options_.wheel_speed_constraint_mps > 0) {
      num_constraints_ += derivatives_.back()->NumWheelSpeeds();
    }
    if (options_.wheel_acceleration_constraint_mps2 > 0) {
      num_constraints_ += derivatives_.back()->NumWheelSpeeds();
    }
  }
  if (!derivatives_supported_) {
    num_residuals_ = 0;
    num_constraints_ = 0;
  }
  // Cases in SIMD lanes: a population's candidates side by side in EvaluateBatch, and, when
  // two or more cases share a structure, the cases of one Evaluate.
  for (const auto& c : cases_) {
    if (models::BatchRolloutSupports(*c.loop)) batch_width_ = models::BatchRolloutLanes();
  }
  for (std::size_t i = 1; i < cases_.size(); ++i) {
    cases_in_lanes_ = cases_in_lanes_ ||
                      models::BatchRolloutCompatible(*cases_[i - 1].loop, *cases_[i].loop);
  }
  if (!derivatives_supported_ && constrained) {
    throw std::invalid_argument("TrackingProblem: wheel-speed constraints need derivatives; " +
                                unsupported_reason_);
  }
}

TrackingCase MakeTrackingCase(const CaseConfig& config, double weight) {
  return TrackingCase(config.name, BuildClosedLoop<double>(config), weight,
                      config.objective_terms);
}

std::vector<TrackingCase> MakePerturbedTrackingCases(const CaseConfig& config, double weight,
                                                     const SuitePerturbations& perturbations,
                                                     int case_index) {
  if (!perturbations.Any()) return {MakeTrackingCase(config, weight)};
  std::vector<TrackingCase> copies;
  const auto reference = SampleCaseReference(config);
  for (int s = 0; s < perturbations.samples; ++s) {
    PerturbedLoop p = MakePerturbedLoop(config, perturbations, case_index, s, reference);
    copies.emplace_back(config.name + "/" + std::to_string(s), std::move(p.loop), weight,
                        config.objective_terms, std::move(p.perturbation));
  }
  return copies;
}

TrackingProblem::TrackingProblem(const CaseConfig& config, TrackingProblemOptions options)
    : TrackingProblem(std::vector<TrackingCase>{MakeTrackingCase(config)}, options) {}

std::string TrackingProblem::Name() const {
  if (!name_.empty()) return name_;
  std::string name;
  for (const auto& c : cases_) name += (name.empty() ? "" : "+") + c.name;
  return name;
}

solvers::Bounds TrackingProblem::GetBounds() const {
  const models::ParameterBox box = cases_.front().loop->controller().DefaultBox();
  return {box.lower, box.upper};
}

void TrackingProblem::CheckSize(std::span<const double> x, const char* method) const {
  if (static_cast<int>(x.size()) != dimension_) {
    throw std::invalid_argument(std::string("TrackingProblem::") + method + ": x has " +
                                std::to_string(x.size()) + " entries; the problem has " +
                                std::to_string(dimension_));
  }
}

double TrackingProblem::Evaluate(std::span<const double> x) const {
  CheckSize(x, "Evaluate");
  // IEEE arithmetic lets an infinite weight through a saturating sigmoid as a finite
  // output; the documented contract is simpler: any non-finite weight scores +infinity.
  for (double v : x) {
    if (!std::isfinite(v)) return std::numeric_limits<double>::infinity();
  }
  double j = 0;
  if (cases_in_lanes_) {
    thread_local std::vector<models::BatchLane> lanes;
    thread_local std::vector<models::RolloutSums> sums;
    lanes.clear();
    for (const auto& c : cases_) lanes.push_back({c.loop.get(), x.data(), PerturbationOf(c)});
    sums.resize(lanes.size());
    models::RunRolloutBatch(lanes, sums);
    j = CombineCases(sums.data(), 1);
  } else {
    for (const auto& c : cases_) {
      // A perturbed case through the batch's single-rollout path: TrackingObjective's bits.
      const double objective =
          c.perturbation ? ObjectiveOfSums(c.terms, c.loop->timing().horizon,
                                           models::RunRolloutSums(
                                               {c.loop.get(), x.data(), PerturbationOf(c)}))
                         : TrackingObjective(*c.loop, c.terms, x);
      j += c.weight * objective;
    }
    j /= total_weight_;
  }
  // NaN weights and overflowing rollouts both end here: +inf keeps every solver's ordering
  // well defined.
  return std::isfinite(j) ? j : std::numeric_limits<double>::infinity();
}

void TrackingProblem::TraceBlock(std::span<const double> x, std::size_t begin,
                                 std::size_t end, const double** traces) const {
  // The traces live in the calling thread's buffer, grown once.
  thread_local std::vector<models::BatchLane> lanes;
  thread_local std::vector<models::RolloutSums> sums;
  thread_local std::vector<double> buffer;
  std::size_t case_of[2 * models::kBatchRolloutMaxLanes];  // lane -> case in the block
  std::size_t size = 0;
  for (std::size_t i = begin; i < end; ++i) size += derivatives_[i]->TraceSize();
  if (buffer.size() < size) buffer.resize(size);
  lanes.clear();
  std::size_t offset = 0;
  for (std::size_t i = begin; i < end; ++i) {
    // A case that would run alone keeps no trace: its pass computes its own rollout. So does
    // a perturbed case (traces are of nominal rollouts): it is left out of the lanes.
    traces[i - begin] = nullptr;
    if (cases_[i].perturbation) continue;
    models::BatchLane lane{cases_[i].loop.get(), x.data()};
    lane.trace_only = true;
    if (derivatives_[i]->TraceSize() > 0) lane.trace = buffer.data() + offset;
    offset += derivatives_[i]->TraceSize();
    lanes.push_back(lane);
    case_of[lanes.size() - 1] = i - begin;
  }
  sums.assign(lanes.size(), models::RolloutSums{});
  models::RunRolloutBatch(lanes, sums);
  for (std::size_t l = 0; l < lanes.size(); ++l) {
    if (sums[l].traced) traces[case_of[l]] = lanes[l].trace;
  }
}

template <class Visit>
bool TrackingProblem::ForEachCase(std::span<const double> x, Visit visit) const {
  const std::size_t block =
      cases_in_lanes_ ? 2 * static_cast<std::size_t>(models::BatchRolloutLanes()) : 1;
  const double* traces[2 * models::kBatchRolloutMaxLanes] = {};
  for (std::size_t begin = 0; begin < cases_.size(); begin += block) {
    const std::size_t end = std::min(cases_.size(), begin + block);
    if (cases_in_lanes_) TraceBlock(x, begin, end, traces);
    for (std::size_t i = begin; i < end; ++i) {
      if (!visit(i, traces[i - begin])) return false;
    }
  }
  return true;
}

double TrackingProblem::CombineCases(const models::RolloutSums* sums, std::size_t stride) const {
  double j = 0;
  for (std::size_t i = 0; i < cases_.size(); ++i) {
    const TrackingCase& c = cases_[i];
    j += c.weight * ObjectiveOfSums(c.terms, c.loop->timing().horizon, sums[i * stride]);
  }
  return j / total_weight_;
}

void TrackingProblem::EvaluateBatch(std::span<const double* const> candidates,
                                    std::span<double> values) const {
  if (values.size() != candidates.size()) {
    throw std::invalid_argument("TrackingProblem::EvaluateBatch: " +
                                std::to_string(candidates.size()) + " candidates but " +
                                std::to_string(values.size()) + " values");
  }
  const std::size_t n = static_cast<std::size_t>(dimension_);
  // The candidates Evaluate would roll out (every weight finite); the others score +inf.
  thread_local std::vector<std::size_t> finite;
  thread_local std::vector<models::BatchLane> lanes;
  thread_local std::vector<models::RolloutSums> sums;
  finite.clear();
  for (std::size_t c = 0; c < candidates.size(); ++c) {
    if (AllFinite(std::span<const double>(candidates[c], n))) {
      finite.push_back(c);
    } else {
      values[c] = kInf;
    }
  }
  // Case-major, so that the candidates of one case fill a chunk and share its reference.
  lanes.clear();
  for (const auto& c : cases_) {
    for (std::size_t f : finite) lanes.push_back({c.loop.get(), candidates[f], PerturbationOf(c)});
  }
  sums.resize(lanes.size());
  models::RunRolloutBatch(lanes, sums);
  for (std::size_t p = 0; p < finite.size(); ++p) {
    const double j = CombineCases(sums.data() + p, finite.size());
    values[finite[p]] = std::isfinite(j) ? j : kInf;
  }
}

double TrackingProblem::EvaluateWithGradient(std::span<const double> x,
                                             std::span<double> gradient) const {
  CheckSize(x, "EvaluateWithGradient");
  if (static_cast<int>(gradient.size()) != dimension_) {
    throw std::invalid_argument("TrackingProblem::EvaluateWithGradient: gradient has " +
                                std::to_string(gradient.size()) + " entries; the problem has " +
                                std::to_string(dimension_));
  }
  if (!derivatives_supported_) {
    throw std::logic_error("TrackingProblem '" + Name() + "' has no gradient: " +
                           unsupported_reason_);
  }
  std::fill(gradient.begin(), gradient.end(), 0.0);
  if (!AllFinite(x)) return kInf;
  DerivativeWorkspace& workspace = ThreadWorkspace();
  // The same sum, in the same order, as Evaluate: the value is bit-identical.
  double j = 0;
  ForEachCase(x, [&](std::size_t i, const double* trace) {
    j += cases_[i].weight * derivatives_[i]->CostAndGradient(
                                x, cases_[i].weight / total_weight_, gradient, &workspace, trace);
    return true;
  });
  j /= total_weight_;
  if (!std::isfinite(j) || !AllFinite(gradient)) {
    std::fill(gradient.begin(), gradient.end(), 0.0);
    return kInf;
  }
  return j;
}

bool TrackingProblem::EvaluateResiduals(std::span<const double> x, std::span<double> residuals,
                                        std::span<double> jacobian) const {
  CheckSize(x, "EvaluateResiduals");
  if (!derivatives_supported_) {
    throw std::logic_error("TrackingProblem '" + Name() + "' has no residuals: " +
                           unsupported_reason_);
  }
  const std::size_t n = static_cast<std::size_t>(dimension_);
  if (residuals.size() != static_cast<std::size_t>(num_residuals_) ||
      (!jacobian.empty() && jacobian.size() != residuals.size() * n)) {
    throw std::invalid_argument("TrackingProblem::EvaluateResiduals: residuals must have " +
                                std::to_string(num_residuals_) + " entries and the Jacobian 0 or " +
                                std::to_string(num_residuals_ * n));
  }
  auto fail = [&] {
    std::fill(residuals.begin(), residuals.end(), kInf);
    std::fill(jacobian.begin(), jacobian.end(), 0.0);
    return false;
  };
  if (!AllFinite(x)) return fail();
  DerivativeWorkspace& workspace = ThreadWorkspace();
  std::size_t row = 0;
  const bool finite = ForEachCase(x, [&](std::size_t i, const double* trace) {
    const RolloutDerivatives& d = *derivatives_[i];
    const std::size_t rows = static_cast<std::size_t>(d.NumResiduals());
    RolloutDerivatives::ForwardOutputs out;
    out.residual_scale = std::sqrt(cases_[i].weight / total_weight_);
    out.residuals = residuals.subspan(row, rows);
    if (!jacobian.empty()) out.residual_jacobian = jacobian.subspan(row * n, rows * n);
    out.trace = trace;
    row += rows;
    return d.Forward(x, out, &workspace);
  });
  return finite || fail();
}

solvers::ConstraintBounds TrackingProblem::GetConstraintBounds() const {
  solvers::ConstraintBounds bounds;
  for (const auto& d : derivatives_) {
    const std::size_t rows = static_cast<std::size_t>(d->NumWheelSpeeds());
    for (double limit : {options_.wheel_speed_constraint_mps,
                         options_.wheel_acceleration_constraint_mps2}) {
      if (limit > 0) {
        bounds.lower.insert(bounds.lower.end(), rows, -limit);
        bounds.upper.insert(bounds.upper.end(), rows, limit);
      }
    }
  }
  return bounds;
}

bool TrackingProblem::EvaluateConstraints(std::span<const double> x, std::span<double> values,
                                          std::span<double> jacobian) const {
  CheckSize(x, "EvaluateConstraints");
  if (num_constraints_ == 0) {
    throw std::logic_error("TrackingProblem '" + Name() + "' has no constraints (set "
                           "TrackingProblemOptions::wheel_speed_constraint_mps)");
  }
  const std::size_t n = static_cast<std::size_t>(dimension_);
  if (values.size() != static_cast<std::size_t>(num_constraints_) ||
      (!jacobian.empty() && jacobian.size() != values.size() * n)) {
    throw std::invalid_argument("TrackingProblem::EvaluateConstraints: values must have " +
                                std::to_string(num_constraints_) +
                                " entries and the Jacobian 0 or " +
                                std::to_string(num_constraints_ * n));
  }
  if (!AllFinite(x)) return false;
  DerivativeWorkspace& workspace = ThreadWorkspace();
  const bool speeds = options_.wheel_speed_constraint_mps > 0;
  const bool accelerations = options_.wheel_acceleration_constraint_mps2 > 0;
  std::size_t row = 0;
  return ForEachCase(x, [&](std::size_t c, const double* trace) {
    const RolloutDerivatives* d = derivatives_[c].get();
    const std::size_t rows = static_cast<std::size_t>(d->NumWheelSpeeds());
    // The commanded wheel speeds go to their constraint rows, or (accelerations only) to the
    // calling thread's scratch, which grows once.
    thread_local std::vector<double> scratch_wheels, scratch_jacobian;
    std::span<double> wheels, wheel_jacobian;
    if (speeds) {
      wheels = values.subspan(row, rows);
      if (!jacobian.empty()) wheel_jacobian = jacobian.subspan(row * n, rows * n);
      row += rows;
    } else {
      if (scratch_wheels.size() < rows) scratch_wheels.resize(rows);
      wheels = std::span<double>(scratch_wheels.data(), rows);
      if (!jacobian.empty()) {
        if (scratch_jacobian.size() < rows * n) scratch_jacobian.resize(rows * n);
        wheel_jacobian = std::span<double>(scratch_jacobian.data(), rows * n);
      }
    }
    RolloutDerivatives::ForwardOutputs out;
    out.wheels = wheels;
    out.wheel_jacobian = wheel_jacobian;
    out.trace = trace;
    if (!d->Forward(x, out, &workspace)) return false;
    if (!accelerations) return true;
    // (c[k] - c[k-1]) / dt, c[-1] = 0, and its rows.
    const double inv_dt = 1.0 / d->loop().timing().dt_s;
    for (std::size_t i = 0; i < rows; ++i) {
      const double previous = i >= 2 ? wheels[i - 2] : 0.0;
      values[row + i] = (wheels[i] - previous) * inv_dt;
      if (jacobian.empty()) continue;
      double* target = jacobian.data() + (row + i) * n;
      const double* now = wheel_jacobian.data() + i * n;
      if (i >= 2) {
        const double* before = wheel_jacobian.data() + (i - 2) * n;
        for (std::size_t j = 0; j < n; ++j) target[j] = (now[j] - before[j]) * inv_dt;
      } else {
        for (std::size_t j = 0; j < n; ++j) target[j] = now[j] * inv_dt;
      }
    }
    row += rows;
    return true;
  });
}

}  // namespace kinetune::toolbox
