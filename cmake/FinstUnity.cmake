# Unity builds of finst's own multi-file targets (never exported).
#
# Most of a finst translation unit's compile time is its headers: PCL's point
# types, Eigen's decompositions that the inline stages instantiate, gtest,
# CLI11, nlohmann_json. A unity build compiles a target's sources in batches
# of `batch` files, one translation unit each, so those headers are parsed and
# instantiated once a batch rather than once a file. Sources named in SKIP
# (a file that is a long compile on its own, e.g. the pipeline instantiated for
# every point type) stay translation units of their own, so that the two
# cores share them. FINST_UNITY_BUILD=OFF gives one translation unit a file
# again (quicker rebuilds after touching one test file).
function(finst_unity target batch)
  cmake_parse_arguments(PARSE_ARGV 2 arg "" "" "SKIP")
  if(NOT FINST_UNITY_BUILD)
    return()
  endif()
  set_target_properties(${target} PROPERTIES UNITY_BUILD ON UNITY_BUILD_BATCH_SIZE ${batch})
  if(arg_SKIP)
    set_source_files_properties(${arg_SKIP} PROPERTIES SKIP_UNITY_BUILD_INCLUSION ON)
  endif()
endfunction()
