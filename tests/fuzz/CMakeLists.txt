# libFuzzer targets (Clang, FINST_FUZZ=ON): the PCD reader and
# Individuator::process on hostile generated clouds. scripts/test runs each
# for a short while over its seed corpus in corpus/<name>; docs/reliability.md
# says how to run them longer.
#
# libFuzzer's coverage is compiled into these targets and into a copy of the
# library sources they reach (finst_fuzzed), not into the rest of the tree:
# the tests there run with ASan + UBSan alone. finst_fuzzed comes first at
# link time, so the fuzzed code is the instrumented copy; finst::finst brings
# the include folders and dependencies.
#
# The pipeline (src/pipeline/individuator.cpp, the longest compile of the tree)
# is in that copy only with FINST_FUZZ_PIPELINE_COVERAGE=ON, for long runs of
# finst_fuzz_individuator (docs/reliability.md). Off, the fuzzer's coverage
# stops at the hostile clouds it builds and the renderer, which is all that
# the test command's 30 s smoke run of a few hundred inputs can use.
option(FINST_FUZZ_PIPELINE_COVERAGE "Compile libFuzzer's coverage into the pipeline too (long fuzz runs)" OFF)
set(finst_fuzzed_sources "pcd_parser|pcd_sequence|output_folder|sequence_info|render")
if(FINST_FUZZ_PIPELINE_COVERAGE)
  string(APPEND finst_fuzzed_sources "|pipeline/individuator")
endif()
list(FILTER FINST_SOURCES INCLUDE REGEX "${finst_fuzzed_sources}")
list(TRANSFORM FINST_SOURCES PREPEND "${PROJECT_SOURCE_DIR}/")
add_library(finst_fuzzed STATIC ${FINST_SOURCES})
target_link_libraries(finst_fuzzed PUBLIC finst::finst)
target_include_directories(finst_fuzzed SYSTEM PRIVATE
  $<TARGET_PROPERTY:nlohmann_json::nlohmann_json,INTERFACE_INCLUDE_DIRECTORIES>)
target_compile_options(finst_fuzzed PUBLIC -fsanitize=fuzzer-no-link)
finst_target_warnings(finst_fuzzed)
finst_unity(finst_fuzzed 8 SKIP "${PROJECT_SOURCE_DIR}/src/pipeline/individuator.cpp")

add_executable(finst_fuzz_pcd fuzz_pcd_reader.cpp)
add_executable(finst_fuzz_individuator fuzz_individuator.cpp)
foreach(target finst_fuzz_pcd finst_fuzz_individuator)
  target_link_libraries(${target} PRIVATE finst_fuzzed)
  target_include_directories(${target} PRIVATE "${PROJECT_SOURCE_DIR}/tests")
  target_link_options(${target} PRIVATE -fsanitize=fuzzer)
  finst_target_warnings(${target})
endforeach()
