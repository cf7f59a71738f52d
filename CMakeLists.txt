cmake_minimum_required(VERSION 3.16)

# C is enabled on purpose: PCL 1.13's components pull in VTK, whose VTK::mpi
# target needs MPI::MPI_C. A project that links PCL with CXX alone fails at
# generate time.
project(finst VERSION 0.1.0 LANGUAGES C CXX
        DESCRIPTION "Unsupervised object individuation and tracking in RGB-D point-cloud sequences")

if(CMAKE_PROJECT_NAME STREQUAL PROJECT_NAME)
  set(FINST_TOP_LEVEL ON)
else()
  set(FINST_TOP_LEVEL OFF)
endif()

option(FINST_BUILD_TESTS "Build the finst tests" ${FINST_TOP_LEVEL})
option(FINST_BUILD_BENCHMARKS "Build the finst benchmarks (Google Benchmark)" ${FINST_TOP_LEVEL})
option(FINST_BUILD_EXAMPLES "Build the finst examples" ${FINST_TOP_LEVEL})
option(FINST_SANITIZE "Build finst, its tests and tools with AddressSanitizer + UndefinedBehaviorSanitizer" OFF)
option(FINST_WERROR "Treat compiler warnings as errors in finst's own targets" OFF)
option(FINST_UNITY_BUILD "Compile finst's multi-file targets in batches of sources (cmake/FinstUnity.cmake)" ON)
option(FINST_FUZZ "Build the libFuzzer targets in tests/fuzz (Clang; ASan + UBSan on the whole tree)" OFF)
# The Python module: on when pybind11 is installed (pybind11-dev), except under the sanitizers
# (an instrumented module needs an instrumented interpreter). Built against Debian's python3
# unless Python_EXECUTABLE says otherwise.
if(NOT Python_EXECUTABLE AND EXISTS /usr/bin/python3)
  set(Python_EXECUTABLE /usr/bin/python3)  # Debian's, with its numpy and pytest
endif()
set(PYBIND11_FINDPYTHON ON)
find_package(pybind11 CONFIG QUIET)
if(pybind11_FOUND AND NOT FINST_SANITIZE AND NOT FINST_FUZZ)
  set(FINST_PYTHON_DEFAULT ${FINST_TOP_LEVEL})
else()
  set(FINST_PYTHON_DEFAULT OFF)
endif()
option(FINST_BUILD_PYTHON "Build the Python module finst (pybind11)" ${FINST_PYTHON_DEFAULT})
# The ROS 1 node (ros/, plain CMake, no catkin workspace): built when Debian's roscpp,
# sensor_msgs, visualization_msgs and std_msgs are installed (ros/CMakeLists.txt looks:
# their CMake files add definitions to the directory that finds them, so only ros/ does).
# Under the sanitizers only its message conversions and their tests are built.
option(FINST_BUILD_ROS "Build the ROS 1 node finst_node (package finst_ros) when the ROS packages are installed"
       ${FINST_TOP_LEVEL})

if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

list(APPEND CMAKE_MODULE_PATH "${CMAKE_CURRENT_SOURCE_DIR}/cmake")
include(FinstDependencies)   # Eigen3, PCL components: FINST_PCL_COMPONENTS / FINST_PCL_TARGETS
include(FinstWarnings)       # finst_target_warnings(), FINST_SANITIZE flags
include(FinstUnity)          # finst_unity(): batches of sources, one translation unit each

include(GNUInstallDirs)
include(CMakePackageConfigHelpers)

# ---------------------------------------------------------------- the library
# Header-mostly: the templated modules live in include/finst/; src/ holds what
# need not be a template (PCD sequence I/O, the scene renderer) and the
# pipeline compiled once for PCL's common point types (finst/pcl/individuator.hpp).
set(FINST_SOURCES
  src/io/pcd_parser.cpp
  src/io/pcd_sequence.cpp
  src/io/output_folder.cpp
  src/io/sequence_info.cpp
  src/pipeline/individuator.cpp
  src/sim/render.cpp
  src/sim/scenario.cpp
  src/sim/simulate.cpp)
add_library(finst STATIC ${FINST_SOURCES})
add_library(finst::finst ALIAS finst)
set_target_properties(finst PROPERTIES POSITION_INDEPENDENT_CODE ON EXPORT_NAME finst)
target_compile_features(finst PUBLIC cxx_std_17)
target_include_directories(finst PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<BUILD_INTERFACE:${CMAKE_CURRENT_BINARY_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(finst PUBLIC Eigen3::Eigen ${FINST_PCL_TARGETS})
# nlohmann_json is header-only and used in src/ alone: its include folder only,
# so that neither the installed nor the build-tree export names it (a static
# library's private link would make every consumer look for it).
target_include_directories(finst SYSTEM PRIVATE
  $<TARGET_PROPERTY:nlohmann_json::nlohmann_json,INTERFACE_INCLUDE_DIRECTORIES>)
finst_target_warnings(finst)
finst_unity(finst 8 SKIP src/pipeline/individuator.cpp)

configure_file(cmake/version.hpp.in "${CMAKE_CURRENT_BINARY_DIR}/include/finst/version.hpp" @ONLY)

# --------------------------------------------------------------------- install
set(FINST_CMAKE_DIR "${CMAKE_INSTALL_LIBDIR}/cmake/finst")
install(TARGETS finst EXPORT finstTargets)
install(DIRECTORY include/finst DESTINATION "${CMAKE_INSTALL_INCLUDEDIR}")
install(FILES "${CMAKE_CURRENT_BINARY_DIR}/include/finst/version.hpp" DESTINATION "${CMAKE_INSTALL_INCLUDEDIR}/finst")
install(EXPORT finstTargets NAMESPACE finst:: DESTINATION "${FINST_CMAKE_DIR}")
install(FILES LICENSE DESTINATION "${CMAKE_INSTALL_DATADIR}/doc/finst")

configure_package_config_file(cmake/finstConfig.cmake.in
  "${CMAKE_CURRENT_BINARY_DIR}/finstConfig.cmake"
  INSTALL_DESTINATION "${FINST_CMAKE_DIR}")
write_basic_package_version_file("${CMAKE_CURRENT_BINARY_DIR}/finstConfigVersion.cmake"
  VERSION ${PROJECT_VERSION} COMPATIBILITY SameMinorVersion)
install(FILES "${CMAKE_CURRENT_BINARY_DIR}/finstConfig.cmake" "${CMAKE_CURRENT_BINARY_DIR}/finstConfigVersion.cmake"
  DESTINATION "${FINST_CMAKE_DIR}")

# Build-tree export: find_package(finst) with finst_DIR pointing at this build.
export(EXPORT finstTargets NAMESPACE finst:: FILE "${CMAKE_CURRENT_BINARY_DIR}/finstTargets.cmake")

# ------------------------------------------------------------ tests and others
if(FINST_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(FINST_BUILD_BENCHMARKS)
  add_subdirectory(benchmarks)
endif()
if(FINST_BUILD_EXAMPLES)
  add_subdirectory(examples)
endif()
if(FINST_FUZZ)
  add_subdirectory(tests/fuzz)
endif()

# ------------------------------------------------------------- API reference
# `cmake --build <build> --target finst_docs` writes <build>/doxygen/html from
# docs/Doxyfile, when Doxygen is installed (it is not needed otherwise).
find_package(Doxygen QUIET)
if(DOXYGEN_FOUND AND FINST_TOP_LEVEL)
  file(WRITE "${CMAKE_CURRENT_BINARY_DIR}/Doxyfile.build"
    "@INCLUDE = ${PROJECT_SOURCE_DIR}/docs/Doxyfile\nOUTPUT_DIRECTORY = ${CMAKE_CURRENT_BINARY_DIR}/doxygen\n")
  add_custom_target(finst_docs COMMAND Doxygen::doxygen "${CMAKE_CURRENT_BINARY_DIR}/Doxyfile.build"
    WORKING_DIRECTORY "${PROJECT_SOURCE_DIR}" COMMENT "API reference in ${CMAKE_CURRENT_BINARY_DIR}/doxygen/html"
    VERBATIM)
endif()

# ---------------------------------------------------------------- the tool
find_package(CLI11 REQUIRED)
find_package(PNG REQUIRED)
find_package(Threads REQUIRED)
# The subcommands in a static library, so that the tests reach its parts
# (images, plots, scoring) without going through argv.
add_library(finst_cli_core STATIC src/cli/sim.cpp src/cli/run.cpp src/cli/config_json.cpp src/cli/eval.cpp
  src/cli/render.cpp src/cli/report.cpp src/cli/bench.cpp src/cli/image.cpp src/cli/frame_image.cpp
  src/cli/svg_plot.cpp src/cli/scoring.cpp src/cli/progress.cpp)
target_include_directories(finst_cli_core PUBLIC "${PROJECT_SOURCE_DIR}/src/cli")
target_link_libraries(finst_cli_core PUBLIC finst::finst CLI11::CLI11 PNG::PNG nlohmann_json::nlohmann_json Threads::Threads)
set_target_properties(finst_cli_core PROPERTIES POSITION_INDEPENDENT_CODE ON)  # linked into the Python module too
finst_target_warnings(finst_cli_core)
finst_unity(finst_cli_core 4)
add_executable(finst_cli src/cli/main.cpp)
set_target_properties(finst_cli PROPERTIES OUTPUT_NAME finst)
target_link_libraries(finst_cli PRIVATE finst_cli_core)
finst_target_warnings(finst_cli)
install(TARGETS finst_cli RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})

# ------------------------------------------------------------ the Python module
if(FINST_BUILD_PYTHON)
  add_subdirectory(python)
endif()

# ------------------------------------------------------------------ the ROS node
if(FINST_BUILD_ROS)
  add_subdirectory(ros)
endif()
