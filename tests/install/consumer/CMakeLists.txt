# A program outside pelt's tree that uses the installed package: tests/install/install_test.sh
# configures it with CMAKE_PREFIX_PATH set to a temporary install prefix.
cmake_minimum_required(VERSION 3.22)
project(pelt_consumer LANGUAGES CXX)
set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)

find_package(pelt 0.1 CONFIG REQUIRED)
add_executable(consumer main.cpp)
target_link_libraries(consumer PRIVATE pelt::pelt)
if(PELT_HAVE_GL)
  # The GL backend is a separate target; linking it registers "gl" with make_frame_renderer.
  target_link_libraries(consumer PRIVATE pelt::gl)
  target_compile_definitions(consumer PRIVATE CONSUMER_HAS_GL=1)
endif()
