#include "pagmo_bridge.h"

#include <algorithm>
#include <span>
#include <stdexcept>

namespace kinetune::solvers::pagmo_adapter {

void Bridge::AfterEvaluation(double f) {
  generation_best_f = std::min(generation_best_f, f);
  ++evaluations_in_call;
  if (evaluations_per_generation <= 0 || evaluations_in_call % evaluations_per_generation != 0) {
    return;
  }
  ++generations_in_call;
  const double best = generation_best_f;
  generation_best_f = std::numeric_limits<double>::infinity();
  if (!context->EndIteration(best)) halted = true;
}

pagmo::vector_double ContextProblem::fitness(const pagmo::vector_double& x) const {
  if (bridge_ == nullptr) throw std::logic_error("ContextProblem used without a bridge");
  if (bridge_->halted || bridge_->refused) throw EvolveHalted();
  double f = 0.0;
  if (!bridge_->context->Evaluate(x, &f)) {
    bridge_->refused = true;
    throw EvolveHalted();
  }
  bridge_->AfterEvaluation(f);
  return {f};
}

pagmo::vector_double ContextProblem::batch_fitness(const pagmo::vector_double& xs) const {
  if (bridge_ == nullptr) throw std::logic_error("ContextProblem used without a bridge");
  if (bridge_->halted || bridge_->refused) throw EvolveHalted();
  const std::size_t n = static_cast<std::size_t>(bridge_->context->dimension());
  const std::size_t count = xs.size() / n;
  std::vector<std::vector<double>> points(count);
  for (std::size_t i = 0; i < count; ++i) {
    points[i].assign(xs.begin() + static_cast<std::ptrdiff_t>(i * n),
                     xs.begin() + static_cast<std::ptrdiff_t>((i + 1) * n));
  }
  pagmo::vector_double fs(count);
  const int done = bridge_->context->EvaluateBatch(points, fs);
  for (int i = 0; i < done; ++i) bridge_->AfterEvaluation(fs[static_cast<std::size_t>(i)]);
  if (static_cast<std::size_t>(done) < count) {
    bridge_->refused = true;
    throw EvolveHalted();
  }
  return fs;
}

std::pair<pagmo::vector_double, pagmo::vector_double> ContextProblem::get_bounds() const {
  const Bounds& b = bridge_->context->bounds();
  return {b.lower, b.upper};
}

std::string ContextProblem::get_name() const {
  return bridge_ == nullptr ? "kinetune" : "kinetune:" + bridge_->context->problem().Name();
}

}  // namespace kinetune::solvers::pagmo_adapter
