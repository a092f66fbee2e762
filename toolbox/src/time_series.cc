#include "kinetune/toolbox/time_series.h"

#include <cstdio>
#include <string>

namespace kinetune::toolbox {

TimeSeries Simulate(const models::ClosedLoop<double>& loop, std::span<const double> params) {
  TimeSeries series;
  series.rows.reserve(loop.timing().horizon);
  const double dt = loop.timing().dt_s;
  const auto& robot = loop.robot();
  series.final_pose = loop.Run(params, [&](const models::StepRecord<double>& s) {
    series.rows.push_back({s.k, s.k * dt, s.pose, s.reference.pose, s.error, s.error_robot,
                           s.wheels, models::ToWheelAngularSpeeds(s.wheels, robot), s.twist});
  });
  return series;
}

std::string ToCsv(const TimeSeries& series, double dt_s) {
  std::string out =
      "k,t_s,x_m,y_m,theta_rad,xr_m,yr_m,thetar_rad,ex_m,ey_m,eth_rad,exm_m,eym_m,ethm_rad,"
      "vr_mps,vl_mps,wr_radps,wl_radps,v_mps,omega_radps\n";
  char line[512];
  for (const auto& r : series.rows) {
    std::snprintf(line, sizeof line,
                  "%d,%.6g,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g,"
                  "%.17g,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g\n",
                  r.k, r.t_s, r.pose.x, r.pose.y, r.pose.theta, r.reference.x, r.reference.y,
                  r.reference.theta, r.error.x, r.error.y, r.error.theta, r.error_robot.x,
                  r.error_robot.y, r.error_robot.theta, r.wheels.right, r.wheels.left,
                  r.wheel_rates_radps.right, r.wheel_rates_radps.left, r.twist.v, r.twist.omega);
    out += line;
  }
  const int n = static_cast<int>(series.rows.size());
  std::snprintf(line, sizeof line, "%d,%.6g,%.17g,%.17g,%.17g,,,,,,,,,,,,,,,\n", n, n * dt_s,
                series.final_pose.x, series.final_pose.y, series.final_pose.theta);
  out += line;
  return out;
}

}  // namespace kinetune::toolbox
