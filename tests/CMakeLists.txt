find_package(GTest REQUIRED)
include(GoogleTest)

# One test executable per module folder: tests/<module>/*_test.cpp -> pelt_<module>_tests.
add_library(pelt_testing STATIC ${PROJECT_SOURCE_DIR}/tests/testing.cpp)
target_include_directories(pelt_testing PUBLIC ${PROJECT_SOURCE_DIR}/tests)
target_link_libraries(pelt_testing PUBLIC pelt::pelt GTest::gtest)
target_compile_definitions(pelt_testing PUBLIC PELT_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
                                               PELT_TEST_DATA="${PROJECT_SOURCE_DIR}/tests/data"
                                               PELT_DATA_DIR="${PROJECT_SOURCE_DIR}/data"
                                               PELT_BINARY="$<TARGET_FILE:pelt>")

file(GLOB _dirs LIST_DIRECTORIES true CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*)
foreach(dir ${_dirs})
  if(IS_DIRECTORY ${dir})
    get_filename_component(mod ${dir} NAME)
    file(GLOB _tsrc CONFIGURE_DEPENDS ${dir}/*_test.cpp)
    if(_tsrc)
      add_executable(pelt_${mod}_tests ${_tsrc})
      target_link_libraries(pelt_${mod}_tests PRIVATE pelt_testing GTest::gtest_main pelt_warnings)
      # A module's tests may include its private headers (src/<module>/*.h), to test stages alone.
      target_include_directories(pelt_${mod}_tests PRIVATE ${PROJECT_SOURCE_DIR}/src/${mod})
      if(TARGET pelt_gl AND mod STREQUAL "gl")
        target_link_libraries(pelt_${mod}_tests PRIVATE pelt_gl)
      endif()
      add_dependencies(pelt_${mod}_tests pelt)
      gtest_discover_tests(pelt_${mod}_tests WORKING_DIRECTORY ${PROJECT_SOURCE_DIR} DISCOVERY_TIMEOUT 60
                           PROPERTIES TIMEOUT 600)
    endif()
  endif()
endforeach()

# Data-driven suites: their test lists come from files read when the test binary starts, so a
# change to one of those files rebuilds the test (and so lists its tests again).
set_property(SOURCE ${CMAKE_CURRENT_SOURCE_DIR}/gallery/gallery_test.cpp APPEND PROPERTY OBJECT_DEPENDS
             ${PROJECT_SOURCE_DIR}/docs/gallery/manifest.tsv)
set_property(SOURCE ${CMAKE_CURRENT_SOURCE_DIR}/fidelity/fidelity_test.cpp APPEND PROPERTY OBJECT_DEPENDS
             ${PROJECT_SOURCE_DIR}/tests/fidelity/baseline.tsv)
set_property(SOURCE ${CMAKE_CURRENT_SOURCE_DIR}/robust/bad_inputs_test.cpp APPEND PROPERTY OBJECT_DEPENDS
             ${PROJECT_SOURCE_DIR}/tests/bad_inputs/cases.json)

# The mesh readers' differential test against assimp (tests/differential): a test-only
# dependency, built when pkg-config finds it; PELT_REQUIRE_ASSIMP=ON (scripts/test.sh) makes a
# missing assimp an error, so CI always runs it.
option(PELT_REQUIRE_ASSIMP "Fail the configure when assimp (the mesh readers' reference) is missing" OFF)
pkg_check_modules(ASSIMP QUIET IMPORTED_TARGET assimp)
if(ASSIMP_FOUND)
  add_executable(pelt_differential_tests ${CMAKE_CURRENT_SOURCE_DIR}/differential/assimp_meshes.cpp)
  target_link_libraries(pelt_differential_tests PRIVATE pelt_testing GTest::gtest_main pelt_warnings
                                                        PkgConfig::ASSIMP)
  add_dependencies(pelt_differential_tests pelt)
  gtest_discover_tests(pelt_differential_tests WORKING_DIRECTORY ${PROJECT_SOURCE_DIR} DISCOVERY_TIMEOUT 60
                       PROPERTIES TIMEOUT 600)
elseif(PELT_REQUIRE_ASSIMP)
  message(FATAL_ERROR "PELT_REQUIRE_ASSIMP is on but pkg-config finds no assimp (scripts/setup.sh installs libassimp-dev)")
else()
  message(STATUS "assimp not found: the mesh readers' differential test is not built")
endif()
