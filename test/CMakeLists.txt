find_package(GTest REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
include(GoogleTest)

add_executable(hytrack_tests
  simulator_test.cc
  error_measures_test.cc
  lmi_test.cc
  controllers_test.cc
  theorem_two_test.cc
  scenario_document_test.cc
  sweep_test.cc
)
target_link_libraries(hytrack_tests PRIVATE hytrack GTest::gtest_main)
target_compile_definitions(hytrack_tests PRIVATE HYTRACK_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
target_compile_options(hytrack_tests PRIVATE ${HYTRACK_WARNINGS})
gtest_discover_tests(hytrack_tests DISCOVERY_TIMEOUT 60)

if(HYTRACK_BUILD_APPS)
  add_executable(hytrack_app_tests compare_app_test.cc)
  target_link_libraries(hytrack_app_tests PRIVATE GTest::gtest_main nlohmann_json::nlohmann_json)
  target_compile_definitions(hytrack_app_tests PRIVATE HYTRACK_CLI="$<TARGET_FILE:hytrack_cli>")
  target_compile_options(hytrack_app_tests PRIVATE ${HYTRACK_WARNINGS})
  add_dependencies(hytrack_app_tests hytrack_cli)
  gtest_discover_tests(hytrack_app_tests DISCOVERY_TIMEOUT 60)
endif()
