# Benchmarks per module (Google Benchmark executables named bench_<module>); `make bench` runs them.
foreach(module core material lab calibrate dem continuum python)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${module}/CMakeLists.txt)
    add_subdirectory(${module})
  endif()
endforeach()
