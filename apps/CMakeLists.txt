find_package(CLI11 REQUIRED)
find_package(nlohmann_json 3 REQUIRED)

add_library(hytrack_app STATIC
  atomic_file.cc
  comparison_report.cc
  figure_writer.cc
  compare_command.cc
)
target_include_directories(hytrack_app PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(hytrack_app PUBLIC hytrack CLI11::CLI11 nlohmann_json::nlohmann_json)
target_compile_options(hytrack_app PRIVATE ${HYTRACK_WARNINGS})

add_executable(hytrack_cli main.cc)
set_target_properties(hytrack_cli PROPERTIES OUTPUT_NAME hytrack)
target_link_libraries(hytrack_cli PRIVATE hytrack_app)
target_compile_options(hytrack_cli PRIVATE ${HYTRACK_WARNINGS})
