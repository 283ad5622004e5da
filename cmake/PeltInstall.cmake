# Install rules: the libraries and headers, the CMake package (find_package(pelt CONFIG) gives
# pelt::pelt, every module as pelt::<module>, and pelt::gl when the GL backend was built), pelt.pc,
# the pelt binary, the bundled data and examples, and the docs. The installed layout:
#   bin/pelt  lib/libpelt_*.{a,so}  lib/cmake/pelt/  lib/pkgconfig/pelt.pc  include/pelt/
#   share/pelt/{data,examples}  share/doc/pelt/
# The binary finds its default scene at bin/../share/pelt/examples (scene_file.cpp), so a prefix
# can be moved or copied as a whole.
include(CMakePackageConfigHelpers)

set(PELT_INSTALL_CMAKEDIR ${CMAKE_INSTALL_LIBDIR}/cmake/pelt CACHE STRING "Where the CMake package goes")
set(PELT_INSTALL_SHAREDIR ${CMAKE_INSTALL_DATADIR}/pelt)

# Top of the module graph first: the order a static link line needs.
set(PELT_INSTALL_MODULES)
foreach(m scene render raster btf material strands sampling metrics geometry io core)
  if(TARGET pelt_${m})
    list(APPEND PELT_INSTALL_MODULES ${m})
  endif()
endforeach()
set(_pelt_export_targets pelt_all pelt_options pelt_warnings)
foreach(m ${PELT_INSTALL_MODULES})
  list(APPEND _pelt_export_targets pelt_${m})
endforeach()
set(PELT_HAVE_GL_PACKAGE OFF)
set(PELT_HAVE_VIEWER_PACKAGE OFF)
if(TARGET pelt_gl)
  set(PELT_HAVE_GL_PACKAGE ON)
  list(APPEND _pelt_export_targets pelt_gl)
  if(TARGET pelt_imgui_backends)
    # Linked into pelt_gl, which may be shared or go into the Python module.
    set_target_properties(pelt_imgui_backends PROPERTIES POSITION_INDEPENDENT_CODE ON)
    set(PELT_HAVE_VIEWER_PACKAGE ON)
    list(APPEND _pelt_export_targets pelt_imgui_backends)
    set_target_properties(pelt_imgui_backends PROPERTIES EXPORT_NAME imgui_backends)
  endif()
endif()
set_target_properties(pelt_all PROPERTIES EXPORT_NAME pelt)
set_target_properties(pelt_options PROPERTIES EXPORT_NAME options)
set_target_properties(pelt_warnings PROPERTIES EXPORT_NAME warnings)

install(TARGETS ${_pelt_export_targets} EXPORT peltTargets
        ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR} COMPONENT devel
        LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR} COMPONENT runtime
        RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR} COMPONENT runtime
        INCLUDES DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
install(TARGETS pelt RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR} COMPONENT runtime)
install(DIRECTORY ${PROJECT_SOURCE_DIR}/include/pelt DESTINATION ${CMAKE_INSTALL_INCLUDEDIR} COMPONENT devel
        FILES_MATCHING PATTERN "*.h")
install(EXPORT peltTargets NAMESPACE pelt:: DESTINATION ${PELT_INSTALL_CMAKEDIR} COMPONENT devel)

configure_package_config_file(${PROJECT_SOURCE_DIR}/cmake/peltConfig.cmake.in
                              ${PROJECT_BINARY_DIR}/peltConfig.cmake INSTALL_DESTINATION ${PELT_INSTALL_CMAKEDIR})
write_basic_package_version_file(${PROJECT_BINARY_DIR}/peltConfigVersion.cmake COMPATIBILITY SameMinorVersion)
install(FILES ${PROJECT_BINARY_DIR}/peltConfig.cmake ${PROJECT_BINARY_DIR}/peltConfigVersion.cmake
        DESTINATION ${PELT_INSTALL_CMAKEDIR} COMPONENT devel)

# pelt.pc: the modules in link order, and what they need (private to a shared build).
set(PELT_PC_LIBS "")
foreach(m ${PELT_INSTALL_MODULES})
  string(APPEND PELT_PC_LIBS " -lpelt_${m}")
endforeach()
string(STRIP "${PELT_PC_LIBS}" PELT_PC_LIBS)
if(PELT_SHARED)
  set(PELT_PC_REQUIRES "glm nlohmann_json tbb")
  set(PELT_PC_REQUIRES_PRIVATE "OpenEXR stb zlib libzip Imath")
else()
  set(PELT_PC_REQUIRES "glm nlohmann_json tbb OpenEXR stb zlib libzip Imath")
  set(PELT_PC_REQUIRES_PRIVATE "")
endif()
# What pelt_options gives a CMake consumer (the headers' SIMD level must match the libraries').
set(PELT_PC_CFLAGS "-DGLM_FORCE_XYZW_ONLY")
if(PELT_NATIVE)
  string(APPEND PELT_PC_CFLAGS " -march=native")
elseif(CMAKE_SYSTEM_PROCESSOR MATCHES "x86_64|AMD64")
  string(APPEND PELT_PC_CFLAGS " -msse4.2")
endif()
# The prefix relative to the .pc file, so a moved prefix still resolves.
file(RELATIVE_PATH PELT_PC_PREFIX_FROM_PCDIR /prefix/${CMAKE_INSTALL_LIBDIR}/pkgconfig /prefix)
string(REGEX REPLACE "/$" "" PELT_PC_PREFIX_FROM_PCDIR "${PELT_PC_PREFIX_FROM_PCDIR}")
configure_file(${PROJECT_SOURCE_DIR}/cmake/pelt.pc.in ${PROJECT_BINARY_DIR}/pelt.pc @ONLY)
install(FILES ${PROJECT_BINARY_DIR}/pelt.pc DESTINATION ${CMAKE_INSTALL_LIBDIR}/pkgconfig COMPONENT devel)

# The bundled data (the Cycles references are test material and stay in the checkout), the
# example scenes (their "../data/..." paths hold in share/pelt as in the checkout), the docs.
install(DIRECTORY ${PROJECT_SOURCE_DIR}/data/ DESTINATION ${PELT_INSTALL_SHAREDIR}/data COMPONENT runtime
        PATTERN references EXCLUDE)
install(DIRECTORY ${PROJECT_SOURCE_DIR}/examples/ DESTINATION ${PELT_INSTALL_SHAREDIR}/examples COMPONENT runtime)
install(FILES ${PROJECT_SOURCE_DIR}/README.md DESTINATION ${CMAKE_INSTALL_DOCDIR} COMPONENT runtime)
install(DIRECTORY ${PROJECT_SOURCE_DIR}/docs/ DESTINATION ${CMAKE_INSTALL_DOCDIR}/docs COMPONENT runtime)

# The install test (tests/install/install_test.sh): installs this build into a temporary prefix,
# moves it, renders the default scene with the moved binary from another folder, and builds and
# runs tests/install/consumer against it with CMake and with pkg-config.
# Not in a sanitizer build: the pkg-config consumer would need the sanitizer's runtime too.
if(PELT_BUILD_TESTS AND NOT PELT_SANITIZE)
  add_test(NAME install.prefix_consumer
           COMMAND bash ${PROJECT_SOURCE_DIR}/tests/install/install_test.sh ${PROJECT_BINARY_DIR}
                   ${PROJECT_SOURCE_DIR}/tests/install/consumer ${CMAKE_COMMAND})
  set_tests_properties(install.prefix_consumer PROPERTIES TIMEOUT 600 RUN_SERIAL ON)
endif()
