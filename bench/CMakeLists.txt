find_package(benchmark REQUIRED)
add_executable(hytrack_bench hytrack_bench.cc)
set_target_properties(hytrack_bench PROPERTIES OUTPUT_NAME hytrack-bench)
target_link_libraries(hytrack_bench PRIVATE hytrack benchmark::benchmark)
target_include_directories(hytrack_bench PRIVATE ${CMAKE_SOURCE_DIR}/test)  # test_doubles.h
target_compile_options(hytrack_bench PRIVATE ${HYTRACK_WARNINGS})
target_compile_definitions(hytrack_bench PRIVATE HYTRACK_SOURCE_DIR="${CMAKE_SOURCE_DIR}")

# CI only checks that the benchmarks run (one short repetition); no speed is asserted.
if(HYTRACK_BUILD_TESTS)
  add_test(NAME hytrack_bench_runs
           COMMAND hytrack_bench --benchmark_min_time=0.001
                   --benchmark_filter=BM_PaperScenario/dissipative|BM_FreeBallPerImpact)
endif()
