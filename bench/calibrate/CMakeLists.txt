add_executable(bench_calibrate bench_calibrate.cpp)
target_link_libraries(bench_calibrate PRIVATE liquefy::calibrate benchmark::benchmark)
liquefy_apply_flags(bench_calibrate)
