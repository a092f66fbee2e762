# The open-loop lower bound of J (issue 4): build/validation/bound/bound --help
add_executable(bound bound.cc)
target_link_libraries(bound PRIVATE kinetune::toolbox CLI11::CLI11 kinetune_warnings)
if(TARGET kinetune::solvers_ceres)
  target_link_libraries(bound PRIVATE kinetune::solvers_ceres)
endif()
if(TARGET kinetune::solvers_ipopt)
  target_link_libraries(bound PRIVATE kinetune::solvers_ipopt)
endif()
target_compile_definitions(bound PRIVATE
  KINETUNE_VALIDATION_RESULTS_DIR="${PROJECT_SOURCE_DIR}/validation/results")

# Ceres / Ipopt fits of the paper's network beside CFA-ABC and the bound:
# build/validation/bound/gradient_fits --help
add_executable(gradient_fits gradient_fits.cc)
target_link_libraries(gradient_fits PRIVATE kinetune::toolbox CLI11::CLI11 kinetune_warnings)
if(TARGET kinetune::solvers_ceres)
  target_link_libraries(gradient_fits PRIVATE kinetune::solvers_ceres)
endif()
if(TARGET kinetune::solvers_ipopt)
  target_link_libraries(gradient_fits PRIVATE kinetune::solvers_ipopt)
endif()
target_compile_definitions(gradient_fits PRIVATE
  KINETUNE_VALIDATION_RESULTS_DIR="${PROJECT_SOURCE_DIR}/validation/results")
