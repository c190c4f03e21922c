# libFuzzer targets (clang only: the `fuzz` preset; scripts/fuzz runs them). Every library is
# instrumented with -fsanitize=fuzzer-no-link,address,undefined (liquefy_apply_flags); the
# targets link -fsanitize=fuzzer (its main).
#
# The case-file reader with the lab and continuum commands compiled in. The DEM command is
# left out: its pair kernel uses GCC vector builtins (__builtin_shuffle) clang lacks.
add_executable(fuzz_case_reader case_reader.cpp ${PROJECT_SOURCE_DIR}/src/app/cmd_lab.cpp
  ${PROJECT_SOURCE_DIR}/src/app/cmd_continuum.cpp)
target_link_libraries(fuzz_case_reader PRIVATE liquefy::app liquefy::lab liquefy::continuum
  CLI11::CLI11 fmt::fmt nlohmann_json::nlohmann_json tomlplusplus::tomlplusplus)
target_compile_definitions(fuzz_case_reader PRIVATE LIQUEFY_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
liquefy_apply_flags(fuzz_case_reader)
target_link_options(fuzz_case_reader PRIVATE -fsanitize=fuzzer)
