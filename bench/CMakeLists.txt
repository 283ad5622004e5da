find_package(benchmark REQUIRED)
# Google Benchmark kernels: every bench/*_bench.cpp goes into one binary, pelt_kernels.
file(GLOB _bsrc CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_bench.cpp)
if(_bsrc)
  add_executable(pelt_kernels ${_bsrc})
  target_link_libraries(pelt_kernels PRIVATE pelt::pelt benchmark::benchmark_main pelt_warnings)
  target_compile_definitions(pelt_kernels PRIVATE PELT_DATA_DIR="${PROJECT_SOURCE_DIR}/data")
endif()
