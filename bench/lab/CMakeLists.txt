add_executable(bench_lab bench_driver.cpp)
target_link_libraries(bench_lab PRIVATE liquefy::lab benchmark::benchmark benchmark::benchmark_main)
liquefy_apply_flags(bench_lab)
