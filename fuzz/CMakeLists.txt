# libFuzzer targets (clang only: the `fuzz` preset; scripts/fuzz runs them). Every library is
# instrumented with -fsanitize=fuzzer-no-link,address,undefined (liquefy_apply_flags); the
# targets link -fsanitize=fuzzer (its main).
#
# The case-file reader with the lab, continuum and DEM commands compiled in (the DEM's pair
# kernel has clang branches for GCC's vector builtins, src/dem/pair_kernel.cpp).
add_executable(fuzz_case_reader case_reader.cpp ${PROJECT_SOURCE_DIR}/src/app/cmd_lab.cpp
  ${PROJECT_SOURCE_DIR}/src/app/cmd_continuum.cpp ${PROJECT_SOURCE_DIR}/src/app/cmd_dem.cpp)
target_link_libraries(fuzz_case_reader PRIVATE liquefy::app liquefy::lab liquefy::continuum
  liquefy::dem CLI11::CLI11 fmt::fmt nlohmann_json::nlohmann_json tomlplusplus::tomlplusplus)
target_compile_definitions(fuzz_case_reader PRIVATE LIQUEFY_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
liquefy_apply_flags(fuzz_case_reader)
target_link_options(fuzz_case_reader PRIVATE -fsanitize=fuzzer)
