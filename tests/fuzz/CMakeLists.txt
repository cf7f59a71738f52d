# libFuzzer targets (Clang, FINST_FUZZ=ON): the PCD reader and
# Individuator::process on hostile generated clouds. scripts/test runs each
# for a short while over its seed corpus in corpus/<name>; docs/reliability.md
# says how to run them longer.
add_executable(finst_fuzz_pcd fuzz_pcd_reader.cpp)
add_executable(finst_fuzz_individuator fuzz_individuator.cpp)
foreach(target finst_fuzz_pcd finst_fuzz_individuator)
  target_link_libraries(${target} PRIVATE finst::finst)
  target_include_directories(${target} PRIVATE "${PROJECT_SOURCE_DIR}/tests")
  target_link_options(${target} PRIVATE -fsanitize=fuzzer)
  finst_target_warnings(${target})
endforeach()
