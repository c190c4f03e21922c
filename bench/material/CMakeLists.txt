add_executable(bench_material bench_material.cpp)
target_link_libraries(bench_material PRIVATE liquefy::material benchmark::benchmark
  benchmark::benchmark_main)
liquefy_apply_flags(bench_material)
