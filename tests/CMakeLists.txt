find_package(GTest REQUIRED)
include(GoogleTest)

# Few executables on purpose: each PCL-including translation unit is costly.
# finst_core_tests: Eigen-only modules. finst_pcl_tests: PCL adaptors and I/O.

# The slowest tests first (ctest starts them in this order, so that under the
# sanitizers the long ones do not run last on one core): the reliability and
# pipeline suites, then the rest.
add_executable(finst_pcl_tests test_reliability.cpp test_pipeline.cpp test_pcl_adaptors.cpp test_io.cpp test_sim.cpp
  test_front_end.cpp test_cli_parts.cpp)
# PCL's own filters and segmentation serve as the oracle of the front end.
find_package(PCL 1.10 REQUIRED COMPONENTS filters sample_consensus search kdtree segmentation)
find_package(Threads REQUIRED)
target_link_libraries(finst_pcl_tests PRIVATE finst::finst finst_cli_core GTest::gtest_main Threads::Threads
  pcl_filters pcl_sample_consensus pcl_search pcl_kdtree pcl_segmentation)
finst_target_warnings(finst_pcl_tests)
finst_unity(finst_pcl_tests 4)
# Real frames for oracle tests (SPEC §9); the tests skip when it is absent.
target_compile_definitions(finst_pcl_tests PRIVATE
  FINST_SHARED_DATA="${PROJECT_SOURCE_DIR}/../shared/data" FINST_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
gtest_discover_tests(finst_pcl_tests DISCOVERY_TIMEOUT 60)

add_executable(finst_core_tests test_gaussian.cpp test_distances.cpp test_pmota.cpp test_imft.cpp test_gmm.cpp
  test_gmm_registration.cpp test_gaussian_sum_filter.cpp test_rng.cpp test_ambiguity.cpp
  test_footprint.cpp test_parameter_table.cpp test_rectification.cpp test_voxel_grid.cpp test_convex_segmentation.cpp
  test_occlusion_bridges.cpp)
target_link_libraries(finst_core_tests PRIVATE finst::finst GTest::gtest_main)
finst_target_warnings(finst_core_tests)
finst_unity(finst_core_tests 4)
gtest_discover_tests(finst_core_tests DISCOVERY_TIMEOUT 60)

if(FINST_SANITIZE)
  # Three kinds of test are left to Release there (each says why): the LCCP baseline (PCL's
  # precompiled SupervoxelClustering frees, with plain free(), Eigen-aligned vectors that the
  # sanitized headers allocated), the simulator's whole-sequence properties (minutes each) and
  # two `finst bench` variations of the command-line test (what they check is arithmetic on
  # options; the sanitized bench still runs every method once there).
  target_compile_definitions(finst_pcl_tests PRIVATE FINST_SANITIZED=1)
endif()

# The command line as a user meets it (exit codes, messages, sim → run → eval).
add_test(NAME finst_cli COMMAND bash "${CMAKE_CURRENT_SOURCE_DIR}/cli/cli_test.sh" $<TARGET_FILE:finst_cli>
  "${CMAKE_CURRENT_BINARY_DIR}/cli_scratch" $<IF:$<BOOL:${FINST_SANITIZE}>,sanitized,release>)
set_tests_properties(finst_cli PROPERTIES TIMEOUT 600 COST 1000)  # long: started first

# The package as a downstream project meets it: in the Release tree only. Under
# the sanitizers these tests would build the same package files again (~2 min
# of the sanitized tests); the library and tools they run are tested there
# through the test executables and the command line.
if(NOT FINST_SANITIZE AND NOT FINST_FUZZ)
  # Consumer test: install finst into a staging prefix, then configure, build and
  # run tests/consumer, a separate project that only knows find_package(finst).
  set(FINST_STAGING "${CMAKE_CURRENT_BINARY_DIR}/staging")
  # The downstream projects are built with this tree's compilers, flags and
  # compiler launcher.
  set(FINST_CONSUMER_TOOLS "-DCMAKE_C_COMPILER=${CMAKE_C_COMPILER}" "-DCMAKE_CXX_COMPILER=${CMAKE_CXX_COMPILER}")
  if(CMAKE_CXX_COMPILER_LAUNCHER)
    list(APPEND FINST_CONSUMER_TOOLS "-DCMAKE_C_COMPILER_LAUNCHER=${CMAKE_CXX_COMPILER_LAUNCHER}"
      "-DCMAKE_CXX_COMPILER_LAUNCHER=${CMAKE_CXX_COMPILER_LAUNCHER}")
  endif()
  add_test(NAME finst_install
    COMMAND "${CMAKE_COMMAND}" --install "${PROJECT_BINARY_DIR}" --prefix "${FINST_STAGING}" --config $<CONFIG>)
  set_tests_properties(finst_install PROPERTIES FIXTURES_SETUP finst_staged)
  add_test(NAME finst_consumer
    COMMAND "${CMAKE_CTEST_COMMAND}" --build-and-test
      "${CMAKE_CURRENT_SOURCE_DIR}/consumer" "${CMAKE_CURRENT_BINARY_DIR}/consumer"
      --build-generator "${CMAKE_GENERATOR}"
      --build-options "-DCMAKE_PREFIX_PATH=${FINST_STAGING}" "-DCMAKE_BUILD_TYPE=$<CONFIG>"
        "-DCMAKE_CXX_FLAGS=${CMAKE_CXX_FLAGS}" ${FINST_CONSUMER_TOOLS}
      --test-command finst_consumer)
  set_tests_properties(finst_consumer PROPERTIES FIXTURES_REQUIRED finst_staged TIMEOUT 900 COST 500)

  # A consumer declared CXX-only gets finstConfig.cmake's message, not a VTK error.
  add_test(NAME finst_consumer_without_c
    COMMAND "${CMAKE_COMMAND}" -S "${CMAKE_CURRENT_SOURCE_DIR}/consumer_cxx_only"
      -B "${CMAKE_CURRENT_BINARY_DIR}/consumer_cxx_only" "-DCMAKE_PREFIX_PATH=${FINST_STAGING}")
  set_tests_properties(finst_consumer_without_c PROPERTIES FIXTURES_REQUIRED finst_staged
    PASS_REGULAR_EXPRESSION "finst needs the C language enabled")

  # The examples as a user builds and runs them (#8): examples/minimal is a
  # downstream project of its own, built against the staged install and run on
  # a short rendered sequence; the in-tree examples run briefly.
  add_test(NAME finst_example_frames
    COMMAND finst_cli sim --scenario apart --seed 3 --frames 30 --output "${CMAKE_CURRENT_BINARY_DIR}/example_frames")
  set_tests_properties(finst_example_frames PROPERTIES FIXTURES_SETUP finst_example_frames)
  # finst_example_minimal_test(<name> <how to find finst> <fixtures> <expected output>)
  function(finst_example_minimal_test name find_option fixtures pass)
    add_test(NAME ${name}
      COMMAND "${CMAKE_CTEST_COMMAND}" --build-and-test
        "${PROJECT_SOURCE_DIR}/examples/minimal" "${CMAKE_CURRENT_BINARY_DIR}/${name}"
        --build-generator "${CMAKE_GENERATOR}"
        --build-options "${find_option}" "-DCMAKE_BUILD_TYPE=$<CONFIG>" "-DCMAKE_CXX_FLAGS=${CMAKE_CXX_FLAGS}"
          ${FINST_CONSUMER_TOOLS}
        --test-command finst_minimal "${CMAKE_CURRENT_BINARY_DIR}/example_frames")
    set_tests_properties(${name} PROPERTIES FIXTURES_REQUIRED "${fixtures}" TIMEOUT 900 PASS_REGULAR_EXPRESSION "${pass}")
  endfunction()
  # Against the staged install: the last frame's three objects printed.
  finst_example_minimal_test(finst_example_minimal "-DCMAKE_PREFIX_PATH=${FINST_STAGING}"
    "finst_staged;finst_example_frames" "frame 29 \\([0-9.]+ ms\\): \\[id [0-9]+, [0-9]+ points at .*\\[id .*\\[id ")
  # Against the build tree (-Dfinst_DIR=<build>, no install).
  finst_example_minimal_test(finst_example_minimal_build_tree "-Dfinst_DIR=${PROJECT_BINARY_DIR}" finst_example_frames
    "frame 29 ")
endif()

if(FINST_BUILD_EXAMPLES)
  add_test(NAME finst_example_stream COMMAND finst_stream 40 apart)
  set_tests_properties(finst_example_stream PROPERTIES TIMEOUT 300
    PASS_REGULAR_EXPRESSION "[0-9]+ frames individuated, [0-9]+ dropped")
  if(EXISTS "${PROJECT_SOURCE_DIR}/../shared/data/mosd/learn")
    add_test(NAME finst_example_mosd_sequence
      COMMAND finst_mosd_sequence "${PROJECT_SOURCE_DIR}/../shared/data/mosd/learn" 17 24)
    set_tests_properties(finst_example_mosd_sequence PROPERTIES TIMEOUT 300 PASS_REGULAR_EXPRESSION "\\| learn24 \\|")
  endif()
endif()
