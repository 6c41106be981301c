# Your own tracking law, compared with the built-in ones, against an installed hytrack:
#   cmake -S examples/custom_controller -B build-custom -DCMAKE_PREFIX_PATH=<hytrack prefix>
cmake_minimum_required(VERSION 3.18)
project(hytrack_custom_controller LANGUAGES CXX)
set(CMAKE_CXX_STANDARD 17)
find_package(hytrack 0.2 REQUIRED)
add_executable(custom_controller main.cc)
target_link_libraries(custom_controller PRIVATE hytrack::hytrack)
