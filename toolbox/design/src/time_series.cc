#include "kinetune/toolbox/design/time_series.h"

#include <cmath>
#include <cstdio>
#include <string>

namespace kinetune::toolbox {

TimeSeries Simulate(const models::ClosedLoop<double>& loop, std::span<const double> params) {
  TimeSeries series;
  series.rows.reserve(loop.timing().horizon);
  const double dt = loop.timing().dt_s;
  const auto& robot = loop.robot();
  series.final_pose = loop.Run(params, [&](const models::StepRecord<double>& s) {
    series.rows.push_back(ToRow(s, dt, robot));
  });
  return series;
}

TimeSeriesRow ToRow(const models::StepRecord<double>& s, double dt_s,
                    const models::DiffDriveParams& robot) {
  return {s.k, s.k * dt_s, s.pose, s.reference.pose, s.error, s.error_robot,
          s.wheels, models::ToWheelAngularSpeeds(s.wheels, robot), s.twist,
          s.reference.twist, s.command};
}

namespace {

// %.17g (round-trips), except that every NaN is written "nan": glibc prints a NaN with its
// sign bit set as "-nan", and a diverged rollout produces both kinds.
void Append(std::string* out, double v, const char* format = "%.17g") {
  char text[40];
  if (std::isnan(v)) {
    *out += "nan";
  } else {
    std::snprintf(text, sizeof text, format, v);
    *out += text;
  }
}

}  // namespace

std::string ToCsv(const TimeSeries& series, double dt_s) {
  std::string out =
      "k,t_s,x_m,y_m,theta_rad,xr_m,yr_m,thetar_rad,ex_m,ey_m,eth_rad,exm_m,eym_m,ethm_rad,"
      "vr_mps,vl_mps,wr_radps,wl_radps,v_mps,omega_radps,vref_mps,wref_radps,vr_cmd_mps,"
      "vl_cmd_mps\n";
  for (const auto& r : series.rows) {
    out += std::to_string(r.k) + ",";
    Append(&out, r.t_s, "%.6g");
    for (double v : {r.pose.x, r.pose.y, r.pose.theta, r.reference.x, r.reference.y,
                     r.reference.theta, r.error.x, r.error.y, r.error.theta, r.error_robot.x,
                     r.error_robot.y, r.error_robot.theta, r.wheels.right, r.wheels.left,
                     r.wheel_rates_radps.right, r.wheel_rates_radps.left, r.twist.v,
                     r.twist.omega, r.reference_twist.v, r.reference_twist.omega,
                     r.commanded.right, r.commanded.left}) {
      out += ",";
      Append(&out, v);
    }
    out += "\n";
  }
  // The pose after the last step, which no error or wheel speed belongs to.
  const int n = static_cast<int>(series.rows.size());
  out += std::to_string(n) + ",";
  Append(&out, n * dt_s, "%.6g");
  for (double v : {series.final_pose.x, series.final_pose.y, series.final_pose.theta}) {
    out += ",";
    Append(&out, v);
  }
  out += ",,,,,,,,,,,,,,,,,,,\n";
  return out;
}

}  // namespace kinetune::toolbox
