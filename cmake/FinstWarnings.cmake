# Warnings and sanitizers for finst's own targets (never exported).
function(finst_target_warnings target)
  if(CMAKE_CXX_COMPILER_ID MATCHES "GNU|Clang")
    target_compile_options(${target} PRIVATE -Wall -Wextra -Wpedantic)
    if(FINST_WERROR)
      target_compile_options(${target} PRIVATE -Werror)
    endif()
  endif()
endfunction()

if(FINST_SANITIZE AND NOT CMAKE_CXX_COMPILER_ID MATCHES "GNU|Clang")
  message(FATAL_ERROR "FINST_SANITIZE needs GCC or Clang")
endif()
if(FINST_FUZZ AND NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  message(FATAL_ERROR "FINST_FUZZ needs Clang (libFuzzer): configure with CC=clang CXX=clang++")
endif()
if(FINST_SANITIZE OR FINST_FUZZ)
  # ASan + UBSan on everything built in this tree (library users, tests, tools).
  # Two of UBSan's checks are left out: object-size (an access beyond an object
  # whose size the compiler knows; ASan checks every access against the real
  # bounds) and pointer-overflow (pointer arithmetic that wraps around the
  # address space). On the inlined Eigen code of the renderer and the stages
  # they made the sanitized tests ~1.8x slower (docs/performance.md).
  # libFuzzer's coverage (-fsanitize=fuzzer-no-link) only on the fuzz targets
  # and their own copy of the code they fuzz (tests/fuzz): on the whole tree it
  # made the tests run about twice as long.
  add_compile_options(-fsanitize=address,undefined -fno-sanitize=object-size,pointer-overflow
                      -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
endif()
