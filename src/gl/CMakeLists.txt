# The OpenGL backend (headless through EGL) and, when GLFW and Dear ImGui are installed, the
# interactive viewer. Everything here is optional: without libepoxy the module is skipped, the
# pelt binary is built without `--backend gl`, and the CPU path is unchanged.
if(NOT PELT_BUILD_GL)
  message(STATUS "pelt: OpenGL backend disabled (PELT_BUILD_GL=OFF)")
  return()
endif()
pkg_check_modules(EPOXY IMPORTED_TARGET epoxy)
if(NOT EPOXY_FOUND)
  message(STATUS "pelt: OpenGL backend skipped: libepoxy not found (scripts/setup.sh installs libepoxy-dev)")
  return()
endif()

pelt_module(gl pelt_render PkgConfig::EPOXY ${CMAKE_DL_LIBS})
target_compile_definitions(pelt_gl PUBLIC PELT_HAVE_GL=1)

# The viewer: GLFW for the window and input, Dear ImGui for the panel. Debian's libimgui-dev
# ships the library (libimgui.a) and the GLFW / OpenGL 3 backends as sources, which are compiled
# here from the package's own copy.
find_package(glfw3 3.3 QUIET)
pkg_check_modules(IMGUI QUIET IMPORTED_TARGET imgui)
set(PELT_IMGUI_BACKENDS /usr/share/doc/libimgui-dev/examples/backends CACHE PATH
    "Folder holding imgui_impl_glfw.cpp and imgui_impl_opengl3.cpp")
if(glfw3_FOUND AND IMGUI_FOUND AND EXISTS ${PELT_IMGUI_BACKENDS}/imgui_impl_glfw.cpp
   AND EXISTS ${PELT_IMGUI_BACKENDS}/imgui_impl_opengl3.cpp)
  add_library(pelt_imgui_backends STATIC ${PELT_IMGUI_BACKENDS}/imgui_impl_glfw.cpp
                                         ${PELT_IMGUI_BACKENDS}/imgui_impl_opengl3.cpp)
  target_include_directories(pelt_imgui_backends PUBLIC ${IMGUI_INCLUDEDIR} ${IMGUI_INCLUDEDIR}/backends)
  target_link_libraries(pelt_imgui_backends PUBLIC PkgConfig::IMGUI glfw ${CMAKE_DL_LIBS})
  target_compile_options(pelt_imgui_backends PRIVATE -w)
  file(GLOB _viewer_src CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/viewer/*.cpp)
  target_sources(pelt_gl PRIVATE ${_viewer_src})
  target_link_libraries(pelt_gl PRIVATE pelt_imgui_backends)
  target_compile_definitions(pelt_gl PUBLIC PELT_HAVE_VIEWER=1)
  message(STATUS "pelt: OpenGL backend and viewer enabled")
else()
  message(STATUS "pelt: OpenGL backend enabled; viewer skipped (needs libglfw3-dev and libimgui-dev)")
endif()
