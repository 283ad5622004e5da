# How pelt's module libraries are built: static (the default) or shared (PELT_SHARED, which
# follows BUILD_SHARED_LIBS when that is set), always position-independent, so the static ones can
# go into a consumer's shared library or the Python module. Included before the modules are made.
include(GNUInstallDirs)

if(DEFINED BUILD_SHARED_LIBS)
  set(_pelt_shared_default ${BUILD_SHARED_LIBS})
else()
  set(_pelt_shared_default OFF)
endif()
option(PELT_SHARED "Build pelt's module libraries as shared libraries (libpelt_*.so)" ${_pelt_shared_default})
if(PELT_SHARED)
  set(PELT_LIBRARY_TYPE SHARED)
else()
  set(PELT_LIBRARY_TYPE STATIC)
endif()

# An installed binary finds the libraries beside its prefix (bin/../lib), wherever the prefix is
# moved.
if(NOT DEFINED CMAKE_INSTALL_RPATH)
  set(CMAKE_INSTALL_RPATH "$ORIGIN/../${CMAKE_INSTALL_LIBDIR}")
endif()

# pelt_library_properties(TARGET NAME): the exported name (pelt::NAME) and, for a shared library,
# its version and --no-undefined, so a shared module still fails to link when it calls a module
# above it: the module graph stays enforced at link time in both kinds.
function(pelt_library_properties target name)
  # Position-independent on the libraries only: the programs (the binary, tests, benchmarks) keep
  # the compiler's default.
  set_target_properties(${target} PROPERTIES EXPORT_NAME ${name} POSITION_INDEPENDENT_CODE ON)
  if(PELT_SHARED)
    # No <target>_EXPORTS define (nothing uses it): the objects compile exactly as in a static
    # build, so ccache shares them between the two kinds.
    set_target_properties(${target} PROPERTIES VERSION ${PROJECT_VERSION} SOVERSION ${PROJECT_VERSION_MAJOR}.${PROJECT_VERSION_MINOR}
                                               DEFINE_SYMBOL "")
    target_link_options(${target} PRIVATE "LINKER:--no-undefined")
  endif()
endfunction()
