# The Python module `pelt` (python/pelt_module.cpp, pybind11): built when pybind11 and Python's
# headers are found (PELT_BUILD_PYTHON, on by default; PELT_REQUIRE_PYTHON makes a missing one an
# error). Its tests (tests/python/) run Debian's python3 with numpy under CTest.
option(PELT_BUILD_PYTHON "Build the Python module (needs pybind11-dev and python3-dev)" ON)
option(PELT_REQUIRE_PYTHON "Fail the configure step when the Python module cannot be built" OFF)
if(NOT PELT_BUILD_PYTHON)
  if(PELT_REQUIRE_PYTHON)
    message(FATAL_ERROR "pelt: PELT_REQUIRE_PYTHON=ON contradicts PELT_BUILD_PYTHON=OFF")
  endif()
  message(STATUS "pelt: Python module disabled (PELT_BUILD_PYTHON=OFF)")
  return()
endif()

if(PELT_SANITIZE)
  # An AddressSanitizer module cannot be loaded into an uninstrumented interpreter.
  if(PELT_REQUIRE_PYTHON)
    message(FATAL_ERROR "pelt: PELT_REQUIRE_PYTHON=ON contradicts PELT_SANITIZE=ON")
  endif()
  message(STATUS "pelt: Python module skipped in a sanitizer build")
  return()
endif()

# Debian's interpreter (with python3-numpy) unless told otherwise: a python3 earlier on PATH (a
# pyenv or venv one) has neither Debian's numpy nor, maybe, its headers.
if(NOT DEFINED Python3_EXECUTABLE AND EXISTS /usr/bin/python3)
  set(Python3_EXECUTABLE /usr/bin/python3)
endif()
find_package(Python3 COMPONENTS Interpreter Development.Module QUIET)
if(Python3_FOUND)
  find_package(pybind11 2.6 CONFIG QUIET)
endif()
if(NOT Python3_FOUND OR NOT pybind11_FOUND)
  if(PELT_REQUIRE_PYTHON)
    message(FATAL_ERROR "pelt: PELT_REQUIRE_PYTHON=ON but python3-dev or pybind11-dev was not found "
                        "(scripts/setup.sh installs them)")
  endif()
  message(STATUS "pelt: Python module skipped: needs python3-dev and pybind11-dev (scripts/setup.sh installs them)")
  return()
endif()

# lib/python3.X/dist-packages: on Debian's python3's path for the prefixes /usr and /usr/local.
set(PELT_INSTALL_PYTHONDIR lib/python${Python3_VERSION_MAJOR}.${Python3_VERSION_MINOR}/dist-packages
    CACHE STRING "Where the Python module is installed, relative to the prefix")
# NO_EXTRAS: no link-time optimisation (pelt's libraries are not built for it) and no stripping.
pybind11_add_module(pelt_python MODULE NO_EXTRAS ${PROJECT_SOURCE_DIR}/python/pelt_module.cpp)
set_target_properties(pelt_python PROPERTIES OUTPUT_NAME pelt LIBRARY_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/python
                                             INSTALL_RPATH "$ORIGIN/../../../${CMAKE_INSTALL_LIBDIR}")
target_link_libraries(pelt_python PRIVATE pelt::pelt pelt_warnings)
if(TARGET pelt_gl)
  target_link_libraries(pelt_python PRIVATE pelt_gl)
endif()
# Where the installed module finds share/pelt, relative to its own folder.
file(RELATIVE_PATH _pelt_py_to_prefix /prefix/${PELT_INSTALL_PYTHONDIR} /prefix)
target_compile_definitions(pelt_python PRIVATE PELT_PY_TO_SHARE="${_pelt_py_to_prefix}${PELT_INSTALL_SHAREDIR}"
                                               PELT_PY_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
install(TARGETS pelt_python LIBRARY DESTINATION ${PELT_INSTALL_PYTHONDIR} COMPONENT python)
message(STATUS "pelt: Python module enabled (${Python3_EXECUTABLE})")

if(PELT_BUILD_TESTS)
  add_test(NAME python.module COMMAND ${Python3_EXECUTABLE} -m unittest -v test_pelt
           WORKING_DIRECTORY ${PROJECT_SOURCE_DIR}/tests/python)
  set_tests_properties(python.module PROPERTIES TIMEOUT 600
                       ENVIRONMENT "PYTHONPATH=${PROJECT_BINARY_DIR}/python;PELT_SOURCE_DIR=${PROJECT_SOURCE_DIR};PELT_BINARY=$<TARGET_FILE:pelt>")
endif()
