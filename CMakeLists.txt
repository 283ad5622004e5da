cmake_minimum_required(VERSION 3.22)
project(pelt VERSION 0.1.0 LANGUAGES C CXX)

# pelt: micropolygon + low-pass BTF rendering of fur, carpet and towel.
# Each module under src/ is its own static library; dependencies point one way:
#   core -> io -> geometry -> sampling, strands -> material, btf -> raster -> render -> scene -> gl -> apps
#   core -> io -> metrics (image comparison: `pelt compare`)
# so an upward include fails to link.

if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()
set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)

option(PELT_BUILD_TESTS "Build the GoogleTest suite" ON)
option(PELT_BUILD_BENCH "Build the Google Benchmark kernels" ON)
option(PELT_BUILD_GL "Build the OpenGL backend and viewer" ON)
option(PELT_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(PELT_NATIVE "Optimise for the build machine's CPU (-march=native)" OFF)
option(PELT_FUZZ "Build libFuzzer targets (needs clang)" OFF)
# On by default: pelt builds warning-free with Debian 12's GCC, and a warning is a bug to fix. Both
# README commands then build with the same flags, so neither rebuilds what the other built. Turn it
# off for another compiler whose new warnings should not stop the build.
option(PELT_WERROR "Treat compiler warnings in pelt's own code as errors" ON)
option(PELT_REQUIRE_GL "Fail the configure step when the OpenGL backend cannot be built" OFF)

find_program(PELT_CCACHE ccache)
if(PELT_CCACHE)
  set(CMAKE_CXX_COMPILER_LAUNCHER ${PELT_CCACHE})
  set(CMAKE_C_COMPILER_LAUNCHER ${PELT_CCACHE})
endif()

find_package(glm REQUIRED)
find_package(nlohmann_json 3.10 REQUIRED)
find_package(CLI11 REQUIRED)
find_package(TBB REQUIRED)
find_package(OpenEXR REQUIRED)
find_package(Threads REQUIRED)
find_package(PkgConfig REQUIRED)
pkg_check_modules(STB REQUIRED IMPORTED_TARGET stb)

add_library(pelt_warnings INTERFACE)
target_compile_options(pelt_warnings INTERFACE -Wall -Wextra -Wpedantic -Wshadow -Wno-missing-field-initializers)
if(PELT_WERROR)
  target_compile_options(pelt_warnings INTERFACE -Werror)
endif()

add_library(pelt_options INTERFACE)
target_compile_definitions(pelt_options INTERFACE GLM_FORCE_XYZW_ONLY PELT_VERSION="${PROJECT_VERSION}")
if(PELT_NATIVE)
  target_compile_options(pelt_options INTERFACE -march=native)
else()
  # x86-64-v2 (SSE4.2) is on every x86-64 machine of the last decade; AVX2 paths are chosen at run time.
  if(CMAKE_SYSTEM_PROCESSOR MATCHES "x86_64|AMD64")
    target_compile_options(pelt_options INTERFACE -msse4.2)
  endif()
endif()
if(PELT_SANITIZE)
  target_compile_options(pelt_options INTERFACE -fsanitize=address,undefined -fno-omit-frame-pointer
                                                -fno-sanitize-recover=undefined)
  target_link_options(pelt_options INTERFACE -fsanitize=address,undefined)
endif()

# Library kind, position-independent code and install paths (cmake/PeltLibrary.cmake).
include(${PROJECT_SOURCE_DIR}/cmake/PeltLibrary.cmake)

# pelt_module(NAME DEPS...): a library (static, or shared with PELT_SHARED) from src/NAME/*.cpp,
# public headers in include/.
function(pelt_module name)
  file(GLOB _src CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/src/${name}/*.cpp)
  add_library(pelt_${name} ${PELT_LIBRARY_TYPE} ${_src})
  add_library(pelt::${name} ALIAS pelt_${name})
  target_include_directories(pelt_${name} PUBLIC $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}/include>
                                                 $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>
                                          PRIVATE ${PROJECT_SOURCE_DIR}/src/${name})
  target_link_libraries(pelt_${name} PUBLIC pelt_options ${ARGN} PRIVATE pelt_warnings)
  pelt_library_properties(pelt_${name} ${name})
endfunction()

pelt_module(core glm::glm TBB::tbb Threads::Threads)
pelt_module(io pelt_core nlohmann_json::nlohmann_json)
target_link_libraries(pelt_io PRIVATE PkgConfig::STB OpenEXR::OpenEXR)
pelt_module(geometry pelt_io)
pelt_module(metrics pelt_io)
foreach(m sampling strands material btf raster render scene gl)
  if(EXISTS ${PROJECT_SOURCE_DIR}/src/${m}/CMakeLists.txt)
    add_subdirectory(src/${m})
  endif()
endforeach()

add_library(pelt_all INTERFACE)
add_library(pelt::pelt ALIAS pelt_all)
foreach(m core io geometry metrics sampling strands material btf raster render scene)
  if(TARGET pelt_${m})
    target_link_libraries(pelt_all INTERFACE pelt_${m})
  endif()
endforeach()

file(GLOB _app_src CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/apps/pelt/*.cpp)
add_executable(pelt ${_app_src})
target_link_libraries(pelt PRIVATE pelt::pelt CLI11::CLI11 pelt_warnings)
if(TARGET pelt_gl)
  target_link_libraries(pelt PRIVATE pelt_gl)
  target_compile_definitions(pelt PRIVATE PELT_HAVE_GL=1)
endif()

if(PELT_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(PELT_BUILD_BENCH AND EXISTS ${PROJECT_SOURCE_DIR}/bench/CMakeLists.txt)
  add_subdirectory(bench)
endif()
if(PELT_FUZZ AND EXISTS ${PROJECT_SOURCE_DIR}/fuzz/CMakeLists.txt)
  add_subdirectory(fuzz)
endif()

# Install rules, the CMake package (find_package(pelt CONFIG): pelt::pelt, pelt::gl) and pelt.pc.
include(${PROJECT_SOURCE_DIR}/cmake/PeltInstall.cmake)
# The Python module (PELT_BUILD_PYTHON, on when pybind11 is found).
include(${PROJECT_SOURCE_DIR}/cmake/PeltPython.cmake)
