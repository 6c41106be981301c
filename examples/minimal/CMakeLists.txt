# A standalone project that uses an installed hytrack:
#   cmake -S examples/minimal -B build-minimal -DCMAKE_PREFIX_PATH=<hytrack prefix>
cmake_minimum_required(VERSION 3.18)
project(hytrack_minimal LANGUAGES CXX)
set(CMAKE_CXX_STANDARD 17)
find_package(hytrack 0.2 REQUIRED)
add_executable(minimal main.cc)
target_link_libraries(minimal PRIVATE hytrack::hytrack)
