#include "kinetune/toolbox/plant/plant_rollout.h"

#include <algorithm>
#include <cmath>
#include <cstdio>

namespace kinetune::toolbox {

PlantMetrics ComputePlantMetrics(const models::ClosedLoop<double>& loop,
                                 std::span<const double> params, models::PlantSession& plant,
                                 const ObjectiveTerms& terms) {
  PlantMetrics out;
  MetricsAccumulator sums(loop.timing().horizon, loop.timing().dt_s);
  double saturated = 0;
  const models::Pose<double> q_final =
      loop.Run(params, plant, [&](const models::StepRecord<double>& s) {
        sums.Add(s);
        const models::PlantStep& p = plant.Last();
        out.ok = out.ok && p.ok;
        saturated += p.torque_saturated_fraction;
        out.max_slip_mps = std::max(out.max_slip_mps, p.max_slip_mps);
        out.max_mean_torque_nm = std::max(
            {out.max_mean_torque_nm, std::abs(p.mean_torque_nm[0]), std::abs(p.mean_torque_nm[1])});
      });
  out.tracking = sums.Finish(q_final, terms);
  // Every period has the same number of physics steps: the mean of the periods' shares.
  out.torque_saturated_fraction = saturated / loop.timing().horizon;
  return out;
}

PlantTimeSeries SimulateOnPlant(const models::ClosedLoop<double>& loop,
                                std::span<const double> params, models::PlantSession& plant) {
  PlantTimeSeries out;
  out.series.rows.reserve(loop.timing().horizon);
  out.steps.reserve(loop.timing().horizon);
  const double dt = loop.timing().dt_s;
  out.series.final_pose = loop.Run(params, plant, [&](const models::StepRecord<double>& s) {
    out.series.rows.push_back(ToRow(s, dt, loop.robot()));
    out.steps.push_back(plant.Last());
  });
  return out;
}

std::string ToCsv(const PlantTimeSeries& series, double dt_s) {
  const std::string table = ToCsv(series.series, dt_s);
  std::string out;
  out.reserve(table.size() + 80 * (series.steps.size() + 2));
  std::size_t line = 0, begin = 0;
  while (begin < table.size()) {
    const std::size_t end = table.find('\n', begin);
    out.append(table, begin, end - begin);
    if (line == 0) {
      out += ",torque_r_nm,torque_l_nm,torque_saturated_fraction,max_slip_mps";
    } else if (line - 1 < series.steps.size()) {
      const models::PlantStep& p = series.steps[line - 1];
      for (double v : {p.mean_torque_nm[0], p.mean_torque_nm[1], p.torque_saturated_fraction,
                       p.max_slip_mps}) {
        char text[40];
        if (std::isnan(v)) {
          out += ",nan";
        } else {
          std::snprintf(text, sizeof text, ",%.17g", v);
          out += text;
        }
      }
    } else {
      out += ",,,,";  // the final pose's row: no period follows it
    }
    out += '\n';
    ++line;
    begin = end + 1;
  }
  return out;
}

}  // namespace kinetune::toolbox
