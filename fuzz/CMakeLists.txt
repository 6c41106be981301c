# libFuzzer harnesses (clang only): configure a separate build with
#   CC=clang CXX=clang++ cmake -S . -B build-fuzz -DHYTRACK_BUILD_FUZZERS=ON
# which instruments the whole library; scripts/test-fuzz.sh runs each harness for a bounded time
# on its seed corpus in fuzz/corpus/.
foreach(harness scenario_fuzzer expression_fuzzer)
  add_executable(${harness} ${harness}.cc)
  target_link_libraries(${harness} PRIVATE hytrack)
  target_link_options(${harness} PRIVATE -fsanitize=fuzzer)
endforeach()
