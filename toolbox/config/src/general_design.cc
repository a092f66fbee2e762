#include "kinetune/toolbox/config/general_design.h"

namespace kinetune::toolbox {

namespace {

// As a user would write it (`kinetune show-design general` prints it back): the recipe is a
// config, not code, so that a user can copy it and change one thing. The network is trained
// alone and runs under the receding horizon; each choice was measured on the physics plant
// against Kanayama's law tuned per path (docs/suites.md, "Why these choices").
constexpr const char* kGeneral = R"({
  "name": "general",
  "suite": {
    "name": "train",
    "seed": 1,
    "counts": {"circle": 8, "figure_eight": 6, "weave": 8, "lane_change": 8, "curve": 12,
               "straight": 6},
    "speed_mps": [0.025, 0.22],
    "max_turn_rate_radps": 1.05,
    "max_curvature_1pm": 15.0,
    "horizon_s": [60, 90],
    "offset": {"position_m": 0.75, "heading_rad": 1.2},
    "case_weights": "kanayama",
    "case": {
      "extends": "paper-circle",
      "name": "general",
      "dt_s": 0.1,
      "horizon": 630,
      "integrator": "exact_zoh",
      "robot": {"max_wheel_speed_mps": 0.5, "servo_time_constant_s": 0.05},
      "controller": {"type": "mlp",
                     "inputs": ["ex", "ey", "eth", "ex_prev", "ey_prev", "eth_prev",
                                "v_ref", "w_ref", "v_ref_ahead", "w_ref_ahead"],
                     "preview_steps": 5,
                     "hidden_size": 10,
                     "output": "feedforward_twist",
                     "wheel_speed_limit_mps": 0.5,
                     "weight_bound": 3,
                     "receding_horizon": {"steps": 30, "rate_weight": 0.03,
                                          "terminal_weight": 30, "max_iterations": 3}}
    }
  },
  "validation_suite": {
    "name": "validation",
    "seed": 2,
    "counts": {"circle": 4, "figure_eight": 3, "weave": 3, "lane_change": 3, "curve": 6,
               "straight": 1}
  },
  "solver": {"name": "cfa_abc_then_ceres", "options": {"preset": "kinetune", "parallel": true}},
  "seed": 1,
  "budget": 20000,
  "open_loop_bound": false
})";

// The recipe as it was before it designed at the robot's rate: the same suites and solver, the
// paper's Euler step at 2 Hz, an ideal servo, uniform case weights, the open-loop bounds, and a
// receding horizon over the network (validation/results/generalisation-2hz.md measured it; on
// a physics plant it loses to Kanayama's law, generalisation.md).
constexpr const char* kGeneral2HzCase = R"({
  "extends": "paper-circle",
  "name": "general",
  "robot": {"max_wheel_speed_mps": 0.5},
  "controller": {"type": "mlp",
                 "inputs": ["ex", "ey", "eth", "ex_prev", "ey_prev", "eth_prev", "v_ref", "w_ref"],
                 "hidden_size": 10,
                 "output": "feedforward_twist",
                 "wheel_speed_limit_mps": 0.5,
                 "weight_bound": 3,
                 "receding_horizon": {"steps": 20, "rate_weight": 5.0}},
  "objective": {"wheel_rate_weight": 5.0}
})";

DesignConfig Parse(nlohmann::json j, const std::string& name) {
  // The validation paths come from the same ranges and are tracked with the same structure,
  // limits and objective; only their seed and counts differ.
  for (const char* key : {"speed_mps", "max_turn_rate_radps", "max_curvature_1pm", "horizon_s",
                          "offset", "case"}) {
    j["validation_suite"][key] = j["suite"][key];
  }
  return ParseDesignConfig(j, "built-in design '" + name + "'");
}

}  // namespace

DesignConfig GeneralDesign() { return Parse(nlohmann::json::parse(kGeneral), "general"); }

DesignConfig GeneralTwoHertzDesign() {
  nlohmann::json j = nlohmann::json::parse(kGeneral);
  j["name"] = "general-2hz";
  j["suite"]["case"] = nlohmann::json::parse(kGeneral2HzCase);
  j["suite"].erase("case_weights");
  j.erase("open_loop_bound");
  return Parse(j, "general-2hz");
}

}  // namespace kinetune::toolbox
