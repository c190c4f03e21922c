add_executable(bench_continuum bench_continuum.cpp)
target_link_libraries(bench_continuum PRIVATE liquefy::continuum benchmark::benchmark)
liquefy_apply_flags(bench_continuum)
target_compile_definitions(bench_continuum PRIVATE LIQUEFY_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
