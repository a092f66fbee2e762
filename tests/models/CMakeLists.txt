kinetune_add_test_binary(models_test
  closed_loop_test.cc
  controllers_test.cc
  integrators_test.cc
  kinematics_test.cc
  trajectories_test.cc
  tracking_error_test.cc
)
