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
list(FILTER FINST_SOURCES INCLUDE REGEX "pcd_parser|pcd_sequence|output_folder|sequence_info|pipeline/individuator|render")
list(TRANSFORM FINST_SOURCES PREPEND "${PROJECT_SOURCE_DIR}/")
add_library(finst_fuzzed STATIC ${FINST_SOURCES})
target_link_libraries(finst_fuzzed PUBLIC finst::finst)
target_include_directories(finst_fuzzed SYSTEM PRIVATE
  $<TARGET_PROPERTY:nlohmann_json::nlohmann_json,INTERFACE_INCLUDE_DIRECTORIES>)
target_compile_options(finst_fuzzed PUBLIC -fsanitize=fuzzer-no-link)
finst_target_warnings(finst_fuzzed)

add_executable(finst_fuzz_pcd fuzz_pcd_reader.cpp)
add_executable(finst_fuzz_individuator fuzz_individuator.cpp)
foreach(target finst_fuzz_pcd finst_fuzz_individuator)
  target_link_libraries(${target} PRIVATE finst_fuzzed)
  target_include_directories(${target} PRIVATE "${PROJECT_SOURCE_DIR}/tests")
  target_link_options(${target} PRIVATE -fsanitize=fuzzer)
  finst_target_warnings(${target})
endforeach()
