cmake_minimum_required(VERSION 3.18)
project(hytrack VERSION 0.2.0 LANGUAGES CXX)
include(GNUInstallDirs)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(HYTRACK_BUILD_TESTS "Build the GoogleTest suite" ON)
option(HYTRACK_BUILD_APPS "Build the hytrack command line" ON)
option(HYTRACK_BUILD_BENCH "Build the hytrack-bench benchmarks" ON)
option(HYTRACK_BUILD_FUZZERS "Build the libFuzzer harnesses (clang; instruments everything)" OFF)
option(HYTRACK_BUILD_PYTHON "Build the Python module when pybind11 and Python are found" ON)
if(HYTRACK_BUILD_FUZZERS)
  if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
    message(FATAL_ERROR "HYTRACK_BUILD_FUZZERS needs clang (CXX=clang++)")
  endif()
  add_compile_options(-fsanitize=fuzzer-no-link,address,undefined -fno-omit-frame-pointer)
  add_link_options(-fsanitize=address,undefined)
endif()

find_package(SUNDIALS 6.4 REQUIRED COMPONENTS cvode nvecserial sunmatrixdense sunlinsoldense
  sunnonlinsolfixedpoint)
find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(yaml-cpp REQUIRED)
find_package(muparser REQUIRED)

# Public headers are included as "hytrack/<dir>/<file>.h" both in the build tree and once
# installed; in the build tree that prefix is a link to the source root.
set(HYTRACK_BUILD_INCLUDE_DIR ${CMAKE_BINARY_DIR}/include)
file(MAKE_DIRECTORY ${HYTRACK_BUILD_INCLUDE_DIR})
if(NOT EXISTS ${HYTRACK_BUILD_INCLUDE_DIR}/hytrack)
  file(CREATE_LINK ${CMAKE_SOURCE_DIR} ${HYTRACK_BUILD_INCLUDE_DIR}/hytrack SYMBOLIC)
endif()

set(HYTRACK_WARNINGS -Wall -Wextra -Wpedantic)

add_library(hytrack
  solver/sundials_handles.cc
  solver/simulator_options.cc
  solver/hybrid_arc.cc
  solver/simulation_result.cc
  solver/hybrid_problem.cc
  solver/cvode_integrator.cc
  solver/small_vector_operations.cc
  solver/affine_flow_integrator.cc
  solver/affine_root_models.cc
  solver/affine_sliding_flow.cc
  solver/implementation_options.cc
  solver/reference_flow.cc
  solver/sliding_motion.cc
  solver/missed_root_search.cc
  solver/polynomial_sign.cc
  solver/closed_loop_model.cc
  solver/sampled_input.cc
  solver/hybrid_run_one_dof.cc
  solver/hybrid_run_dynamic.cc
  solver/simulator.cc
  solver/extended_reference_builder.cc
  solver/reference_time_basis.cc
  models/validation.cc
  models/force.cc
  models/standard_force.cc
  models/callable_force.cc
  models/expression_error.cc
  models/expression_force.cc
  models/paper_feedforward.cc
  models/paper_reference.cc
  models/paper_example.cc
  models/mechanical_model.cc
  models/impact_law.cc
  models/impact_configuration.cc
  models/lcp.cc
  models/multi_contact_impact.cc
  models/multi_contact_force.cc
  models/one_dof_plant.cc
  models/one_dof_reference.cc
  models/linear_mechanical_model.cc
  models/planar_arm.cc
  models/urdf_arm.cc
  models/expression_mechanical_model.cc
  models/callable_mechanical_model.cc
  models/periodic_impacting_reference.cc
  controllers/tracking_law.cc
  controllers/controller_gains.cc
  controllers/computed_torque_pd.cc
  controllers/impact_linearization.cc
  controllers/dissipative_tracking_law.cc
  controllers/theorem_two_conditions.cc
  controllers/tracking_error_measure.cc
  controllers/extended_reference.cc
  controllers/reference_spreading_law.cc
  controllers/controller_registry.cc
  controllers/error_measures.cc
  controllers/lyapunov.cc
  controllers/lmi.cc
  controllers/tracking_evaluation.cc
  controllers/tracking_evaluator.cc
  controllers/expression_law.cc
  scenario/scenario.cc
  scenario/comparison.cc
  scenario/yaml_reader.cc
  scenario/scenario_builder.cc
  scenario/scenario_plant_section.cc
  scenario/scenario_model_section.cc
  scenario/force_reader.cc
  scenario/spreading_reader.cc
  scenario/scenario_document.cc
  scenario/sweep.cc
  scenario/sweep_definition.cc
  scenario/sweep_journal.cc
)
add_library(hytrack::hytrack ALIAS hytrack)
target_include_directories(hytrack PUBLIC
  $<BUILD_INTERFACE:${HYTRACK_BUILD_INCLUDE_DIR}>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(hytrack PUBLIC
  SUNDIALS::cvode SUNDIALS::nvecserial SUNDIALS::sunmatrixdense SUNDIALS::sunlinsoldense
  SUNDIALS::sunnonlinsolfixedpoint
  Eigen3::Eigen)
target_link_libraries(hytrack PRIVATE yaml-cpp muparser::muparser)
# URDF arms: urdfdom parses the file, Orocos KDL gives M, h and the kinematics (Debian's
# liburdfdom-dev and liborocos-kdl-dev; plain library names, so the installed package needs
# no CMake module of theirs).
find_library(HYTRACK_KDL_LIBRARY orocos-kdl REQUIRED)
find_library(HYTRACK_URDFDOM_LIBRARY urdfdom_model REQUIRED)
# console_bridge (urdfdom's logger, a dependency of liburdfdom-dev): its messages become ours.
find_library(HYTRACK_CONSOLE_BRIDGE_LIBRARY console_bridge REQUIRED)
target_link_libraries(hytrack PRIVATE ${HYTRACK_KDL_LIBRARY} ${HYTRACK_URDFDOM_LIBRARY} ${HYTRACK_CONSOLE_BRIDGE_LIBRARY})
find_package(Threads REQUIRED)
target_link_libraries(hytrack PUBLIC Threads::Threads)
target_compile_options(hytrack PRIVATE ${HYTRACK_WARNINGS})
# The version a sweep journal records (a journal of another version is not resumed).
set_source_files_properties(scenario/sweep_definition.cc PROPERTIES
  COMPILE_DEFINITIONS HYTRACK_VERSION_STRING="${PROJECT_VERSION}")
set_target_properties(hytrack PROPERTIES POSITION_INDEPENDENT_CODE ON)

if(HYTRACK_BUILD_APPS)
  add_subdirectory(apps)
endif()

if(HYTRACK_BUILD_TESTS)
  enable_testing()
  add_subdirectory(test)
endif()

if(HYTRACK_BUILD_BENCH)
  add_subdirectory(bench)
endif()


if(HYTRACK_BUILD_FUZZERS)
  add_subdirectory(fuzz)
endif()

if(HYTRACK_BUILD_PYTHON)
  add_subdirectory(python)
endif()

# ---- Installation: library, public headers and the CMake package hytrack::hytrack -------------
include(GNUInstallDirs)
include(CMakePackageConfigHelpers)
set_target_properties(hytrack PROPERTIES EXPORT_NAME hytrack)
install(TARGETS hytrack EXPORT hytrackTargets
        ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
        LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR})
foreach(dir solver models controllers scenario)
  install(DIRECTORY ${dir}/ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/hytrack/${dir}
          FILES_MATCHING PATTERN "*.h")
endforeach()
set(HYTRACK_CMAKE_DIR ${CMAKE_INSTALL_LIBDIR}/cmake/hytrack)
install(EXPORT hytrackTargets NAMESPACE hytrack:: DESTINATION ${HYTRACK_CMAKE_DIR})
configure_package_config_file(cmake/hytrackConfig.cmake.in
  ${CMAKE_BINARY_DIR}/hytrackConfig.cmake INSTALL_DESTINATION ${HYTRACK_CMAKE_DIR})
write_basic_package_version_file(${CMAKE_BINARY_DIR}/hytrackConfigVersion.cmake
  VERSION ${PROJECT_VERSION} COMPATIBILITY SameMajorVersion)
install(FILES ${CMAKE_BINARY_DIR}/hytrackConfig.cmake ${CMAKE_BINARY_DIR}/hytrackConfigVersion.cmake
        DESTINATION ${HYTRACK_CMAKE_DIR})
if(HYTRACK_BUILD_APPS)
  install(TARGETS hytrack_cli RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
endif()

# The C++ API reference from the headers' Doxygen comments: `cmake --build build --target docs`
# writes the XML that the manual's C++ API page renders (build/docs/doxygen/xml; scripts/docs.sh
# builds the manual). Warnings go to build/docs/doxygen-warnings.log, which must stay empty.
find_package(Doxygen QUIET)
if(DOXYGEN_FOUND)
  set(DOXYGEN_PROJECT_NAME "hytrack")
  set(DOXYGEN_PROJECT_BRIEF "Tracking control of mechanical systems with a unilateral constraint and dissipative impacts")
  set(DOXYGEN_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/docs/doxygen)
  set(DOXYGEN_GENERATE_HTML NO)
  set(DOXYGEN_GENERATE_XML YES)
  set(DOXYGEN_GENERATE_LATEX NO)
  set(DOXYGEN_EXTRACT_PRIVATE NO)
  set(DOXYGEN_WARN_IF_UNDOCUMENTED NO)
  set(DOXYGEN_WARN_LOGFILE ${CMAKE_BINARY_DIR}/docs/doxygen-warnings.log)
  set(DOXYGEN_FILE_PATTERNS "*.h")
  set(DOXYGEN_STRIP_FROM_PATH ${CMAKE_SOURCE_DIR})
  set(DOXYGEN_QUIET YES)
  doxygen_add_docs(docs solver controllers models scenario
                   WORKING_DIRECTORY ${CMAKE_SOURCE_DIR}
                   COMMENT "hytrack C++ API (build/docs/doxygen/xml)")
endif()
