kinetune_add_test_binary(toolbox_test
  case_config_test.cc
  cli_test.cc
  io_test.cc
  reference_vectors_test.cc
  tracking_problem_test.cc
)
