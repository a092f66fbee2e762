#pragma once
// The controller options and actuators the batched rollout covers, each a change to a preset
// case: the tests that compare a batched path with the one-by-one one run every variant.

#include <string>
#include <vector>

#include "kinetune/toolbox/config/case_config.h"

namespace kinetune::toolbox::testing {

struct ControllerVariant {
  std::string name;
  void (*apply)(CaseConfig*);
};

inline std::vector<ControllerVariant> BatchedControllerVariants() {
  return {
      {"feedforward_twist, v_ref and w_ref, hidden 10, limit",
       [](CaseConfig* c) {
         c->controller.Get<MlpKind>().inputs.push_back(models::MlpInput::kReferenceSpeed);
         c->controller.Get<MlpKind>().inputs.push_back(models::MlpInput::kReferenceTurnRate);
         c->controller.Get<MlpKind>().hidden_size = 10;
         c->controller.Get<MlpKind>().output = models::MlpOutput::kFeedforwardTwist;
         c->controller.Get<MlpKind>().wheel_speed_limit_mps = 0.3;
       }},
      {"the twist ahead (preview 3, the last sample over the final steps), lead 0",
       [](CaseConfig* c) {
         c->controller.Get<MlpKind>().inputs = {
             models::MlpInput::kErrorX, models::MlpInput::kErrorY, models::MlpInput::kErrorTheta,
             models::MlpInput::kReferenceTurnRateAhead, models::MlpInput::kReferenceSpeed,
             models::MlpInput::kReferenceSpeedAhead};
         c->controller.Get<MlpKind>().preview_steps = 3;
         c->controller.Get<MlpKind>().output = models::MlpOutput::kFeedforwardTwist;
         c->controller.Get<MlpKind>().wheel_speed_limit_mps = 0.5;
         c->timing.reference_lead = 0;
       }},
      {"twist output, logistic, 3 inputs",
       [](CaseConfig* c) {
         c->controller.Get<MlpKind>().inputs = {
             models::MlpInput::kErrorX, models::MlpInput::kErrorY, models::MlpInput::kErrorTheta};
         c->controller.Get<MlpKind>().hidden_size = 7;
         c->controller.Get<MlpKind>().activation = models::Activation::kLogistic;
         c->controller.Get<MlpKind>().output = models::MlpOutput::kTwist;
       }},
      {"tanh, hidden 1",
       [](CaseConfig* c) {
         c->controller.Get<MlpKind>().activation = models::Activation::kTanh;
         c->controller.Get<MlpKind>().hidden_size = 1;
       }},
      {"actuators: speed and acceleration limits",
       [](CaseConfig* c) {
         c->actuators.max_wheel_speed_mps = 0.4;
         c->actuators.max_wheel_acceleration_mps2 = 0.3;
       }},
      {"actuators: delay and speed limit, lead 0",
       [](CaseConfig* c) {
         c->actuators.delay_steps = 1;
         c->actuators.max_wheel_speed_mps = 0.25;
         c->timing.reference_lead = 0;
       }},
      {"actuators: servo lag",
       [](CaseConfig* c) { c->actuators.servo_time_constant_s = 0.3; }},
      {"actuators: servo lag, delay, speed and acceleration limits",
       [](CaseConfig* c) {
         c->actuators.servo_time_constant_s = 0.05;
         c->actuators.delay_steps = 1;
         c->actuators.max_wheel_speed_mps = 0.4;
         c->actuators.max_wheel_acceleration_mps2 = 0.3;
       }},
      // A residual policy's lanes: Kanayama's law plus the network, the sum saturated.
      {"kanayama_residual: a twist network of 6, the sum limited",
       [](CaseConfig* c) {
         KanayamaResidualKind kind;
         kind.network.hidden_size = 6;
         kind.wheel_speed_limit_mps = 0.4;
         c->controller.kind = kind;
       }},
      {"kanayama_residual: wheel speeds, the error ahead, servo lag, delay and limits",
       [](CaseConfig* c) {
         KanayamaResidualKind kind;
         kind.network.output = models::ControllerOutput::kWheelSpeeds;
         kind.network.hidden_size = 4;
         kind.network.inputs.push_back(models::MlpInput::kErrorAheadX);
         kind.network.inputs.push_back(models::MlpInput::kErrorAheadTheta);
         kind.network.inputs.push_back(models::MlpInput::kReferenceSpeedAhead);
         kind.network.preview_steps = 3;
         c->controller.kind = kind;
         c->actuators.servo_time_constant_s = 0.1;
         c->actuators.delay_steps = 1;
         c->actuators.max_wheel_speed_mps = 0.4;
         c->actuators.max_wheel_acceleration_mps2 = 0.3;
       }},
  };
}

}  // namespace kinetune::toolbox::testing
