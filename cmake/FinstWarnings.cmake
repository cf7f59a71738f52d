# Warnings and sanitizers for finst's own targets (never exported).
function(finst_target_warnings target)
  if(CMAKE_CXX_COMPILER_ID MATCHES "GNU|Clang")
    target_compile_options(${target} PRIVATE -Wall -Wextra -Wpedantic)
    if(FINST_WERROR)
      target_compile_options(${target} PRIVATE -Werror)
    endif()
  endif()
endfunction()

if(FINST_SANITIZE)
  if(NOT CMAKE_CXX_COMPILER_ID MATCHES "GNU|Clang")
    message(FATAL_ERROR "FINST_SANITIZE needs GCC or Clang")
  endif()
  # Applied to everything built in this tree (library users, tests, tools).
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
endif()

if(FINST_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
    message(FATAL_ERROR "FINST_FUZZ needs Clang (libFuzzer): configure with CC=clang CXX=clang++")
  endif()
  # Both sanitizers on everything built in this tree. libFuzzer's coverage
  # (-fsanitize=fuzzer-no-link) only on the fuzz targets and their own copy of
  # the code they fuzz (tests/fuzz): on the whole tree it made the tests run
  # about twice as long.
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
endif()
