find_package(GTest REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
include(GoogleTest)

add_executable(hytrack_tests
  simulator_test.cc
  small_vector_operations_test.cc
  models_test.cc
  multi_contact_impact_test.cc
  multi_contact_force_test.cc
  periodic_reference_test.cc
  simulator_models_test.cc
  simulator_robustness_test.cc
  affine_flow_test.cc
  affine_root_models_test.cc
  reference_flow_test.cc
  error_measures_test.cc
  lmi_test.cc
  controllers_test.cc
  theorem_two_test.cc
  scenario_document_test.cc
  sweep_test.cc
  sliding_test.cc
  implementation_test.cc
  custom_law_test.cc
  long_horizon_test.cc
  sampled_input_test.cc
  arc_recorder_test.cc
  tracking_error_measure_test.cc
  sweep_journal_test.cc
  dissipative_law_ndof_test.cc
  reference_spreading_test.cc
  reference_spreading_models_test.cc
  plant_alone_test.cc
)
target_link_libraries(hytrack_tests PRIVATE hytrack GTest::gtest_main)
# The custom-law example's law, tested as a user would write it.
target_include_directories(hytrack_tests PRIVATE ${CMAKE_SOURCE_DIR}/examples/custom_controller)
target_compile_definitions(hytrack_tests PRIVATE HYTRACK_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
target_compile_options(hytrack_tests PRIVATE ${HYTRACK_WARNINGS})
gtest_discover_tests(hytrack_tests DISCOVERY_TIMEOUT 60)

if(HYTRACK_BUILD_APPS)
  add_executable(hytrack_app_tests compare_app_test.cc cli_test.cc cli_signal_test.cc new_user_test.cc ndof_cli_test.cc
                                 golden_test.cc)
  find_package(PkgConfig REQUIRED)
  pkg_check_modules(MATIO REQUIRED IMPORTED_TARGET matio)
  target_link_libraries(hytrack_app_tests PRIVATE GTest::gtest_main nlohmann_json::nlohmann_json PkgConfig::MATIO)
  target_compile_definitions(hytrack_app_tests PRIVATE HYTRACK_CLI="$<TARGET_FILE:hytrack_cli>"
                             HYTRACK_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
  target_compile_options(hytrack_app_tests PRIVATE ${HYTRACK_WARNINGS})
  add_dependencies(hytrack_app_tests hytrack_cli)
  gtest_discover_tests(hytrack_app_tests DISCOVERY_TIMEOUT 60)
endif()

# sweeps killed at seeded moments and resumed equal the uninterrupted sweep; parts
# merged equal the undivided one (threads here, SIGTERM under mpirun below).
if(HYTRACK_BUILD_APPS)
  add_test(NAME hytrack_sweep_resume_after_kill
           COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/sweep_resume_test.sh $<TARGET_FILE:hytrack_cli>)
endif()

# MPI: `mpirun -np 2 hytrack sweep` writes the same sweep.csv as a threaded run.
if(HYTRACK_BUILD_APPS AND HYTRACK_WITH_MPI AND MPIEXEC_EXECUTABLE)
  add_test(NAME hytrack_mpi_sweep_equals_threaded
           COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/mpi_sweep_test.sh $<TARGET_FILE:hytrack_cli> ${MPIEXEC_EXECUTABLE})
  add_test(NAME hytrack_mpi_sweep_resume_after_sigterm
           COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/sweep_resume_test.sh $<TARGET_FILE:hytrack_cli> ${MPIEXEC_EXECUTABLE})
endif()
