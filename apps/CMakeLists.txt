find_package(CLI11 REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
find_package(MPI COMPONENTS CXX QUIET)
option(HYTRACK_WITH_MPI "Split `hytrack sweep` across MPI ranks (needs OpenMPI)" ${MPI_CXX_FOUND})

find_package(PkgConfig REQUIRED)
pkg_check_modules(MATIO REQUIRED IMPORTED_TARGET matio)

# summary.json, the CSVs, the figures, results.mat and a sweep's files: shared by the command
# line and the Python module (run(out=), sweep(out=)).
add_library(hytrack_report STATIC
  comparison_report.cc
  atomic_file.cc
  arc_stream_writer.cc
  interrupt_guard.cc
  progress_meter.cc
  staged_directory.cc
  figure_writer.cc
  mat_file_writer.cc
  comparison_output.cc
  sweep_output.cc
)
target_include_directories(hytrack_report PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(hytrack_report PUBLIC hytrack nlohmann_json::nlohmann_json PRIVATE PkgConfig::MATIO)
target_compile_options(hytrack_report PRIVATE ${HYTRACK_WARNINGS})
set_target_properties(hytrack_report PROPERTIES POSITION_INDEPENDENT_CODE ON)

add_library(hytrack_app STATIC
  scenario_input.cc
  compare_command.cc
  simulate_command.cc
  check_command.cc
  keys_command.cc
  sweep_session.cc
  sweep_command.cc
  sweep_merge_command.cc
)
target_include_directories(hytrack_app PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(hytrack_app PUBLIC hytrack_report CLI11::CLI11)
target_compile_options(hytrack_app PRIVATE ${HYTRACK_WARNINGS})
if(HYTRACK_WITH_MPI)
  target_link_libraries(hytrack_app PUBLIC MPI::MPI_CXX)
  target_compile_definitions(hytrack_app PUBLIC HYTRACK_WITH_MPI)
  message(STATUS "hytrack sweep: MPI enabled (${MPI_CXX_LIBRARY_VERSION_STRING})")
endif()

add_executable(hytrack_cli main.cc)
set_target_properties(hytrack_cli PROPERTIES OUTPUT_NAME hytrack)
target_link_libraries(hytrack_cli PRIVATE hytrack_app)
target_compile_options(hytrack_cli PRIVATE ${HYTRACK_WARNINGS})
