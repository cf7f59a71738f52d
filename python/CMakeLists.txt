# The Python module `finst` (pybind11): finst.Individuator over numpy arrays,
# finst.read_pcd, finst.pmota. Built against Debian's python3 unless
# Python_EXECUTABLE says otherwise; installed into
# <prefix>/lib/python3.X/dist-packages (FINST_PYTHON_INSTALL_DIR). The
# interpreter is chosen in the top-level CMakeLists.txt.
find_package(Python COMPONENTS Interpreter Development.Module REQUIRED)
find_package(pybind11 CONFIG REQUIRED)

pybind11_add_module(finst_python MODULE NO_EXTRAS finst_module.cpp)  # no LTO: a shorter build
set_target_properties(finst_python PROPERTIES OUTPUT_NAME finst)
target_link_libraries(finst_python PRIVATE finst::finst finst_cli_core)
finst_target_warnings(finst_python)

set(FINST_PYTHON_INSTALL_DIR "lib/python${Python_VERSION_MAJOR}.${Python_VERSION_MINOR}/dist-packages"
    CACHE STRING "Where `finst` is installed under the prefix (Debian's python3 reads <prefix>/lib/python3.X/dist-packages)")
install(TARGETS finst_python LIBRARY DESTINATION "${FINST_PYTHON_INSTALL_DIR}")

if(FINST_BUILD_TESTS)
  execute_process(COMMAND "${Python_EXECUTABLE}" -c "import numpy, pytest" RESULT_VARIABLE finst_python_test_deps
                  OUTPUT_QUIET ERROR_QUIET)
  if(finst_python_test_deps EQUAL 0)
    add_test(NAME python.pytest
             COMMAND "${Python_EXECUTABLE}" -m pytest -q -p no:cacheprovider "${CMAKE_CURRENT_SOURCE_DIR}/tests")
    set_tests_properties(python.pytest PROPERTIES TIMEOUT 600 ENVIRONMENT
      "PYTHONPATH=$<TARGET_FILE_DIR:finst_python>;FINST_CLI=$<TARGET_FILE:finst_cli>;FINST_TEST_TMP=${CMAKE_CURRENT_BINARY_DIR}/pytest")
    # `import finst` from the staged install (tests/CMakeLists.txt installs it there).
    set(finst_staged_python "${PROJECT_BINARY_DIR}/tests/staging/${FINST_PYTHON_INSTALL_DIR}")
    add_test(NAME python.installed
             COMMAND "${Python_EXECUTABLE}" -c
               "import finst, numpy, os, sys; assert os.path.dirname(finst.__file__) == sys.argv[1], finst.__file__; l, o = finst.Individuator().process(numpy.zeros((4, 3))); assert l.shape == (4,)"
               "${finst_staged_python}")
    set_tests_properties(python.installed PROPERTIES FIXTURES_REQUIRED finst_staged WORKING_DIRECTORY "${PROJECT_BINARY_DIR}"
      ENVIRONMENT "PYTHONPATH=${finst_staged_python}")
  else()
    message(STATUS "finst: python3-numpy or python3-pytest missing; the Python tests are not run")
  endif()
endif()
