add_executable(bench_continuum bench_continuum.cpp)
target_link_libraries(bench_continuum PRIVATE liquefy::continuum benchmark::benchmark)
liquefy_apply_flags(bench_continuum)
