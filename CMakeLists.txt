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

if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

list(APPEND CMAKE_MODULE_PATH "${CMAKE_CURRENT_SOURCE_DIR}/cmake")
include(FinstDependencies)   # Eigen3, PCL components: FINST_PCL_COMPONENTS / FINST_PCL_TARGETS
include(FinstWarnings)       # finst_target_warnings(), FINST_SANITIZE flags

include(GNUInstallDirs)
include(CMakePackageConfigHelpers)

# ---------------------------------------------------------------- the library
add_library(finst INTERFACE)
add_library(finst::finst ALIAS finst)
target_compile_features(finst INTERFACE cxx_std_17)
target_include_directories(finst INTERFACE
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<BUILD_INTERFACE:${CMAKE_CURRENT_BINARY_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(finst INTERFACE Eigen3::Eigen ${FINST_PCL_TARGETS})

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
