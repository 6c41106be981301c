find_package(GTest REQUIRED)
include(GoogleTest)

add_executable(hytrack_tests
  simulator_test.cc
)
target_link_libraries(hytrack_tests PRIVATE hytrack GTest::gtest_main)
target_compile_options(hytrack_tests PRIVATE ${HYTRACK_WARNINGS})
gtest_discover_tests(hytrack_tests DISCOVERY_TIMEOUT 60)
