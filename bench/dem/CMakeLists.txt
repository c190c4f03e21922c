add_executable(bench_dem bench_dem.cpp dense_packing.cpp)
target_link_libraries(bench_dem PRIVATE liquefy::dem benchmark::benchmark)
target_compile_definitions(bench_dem PRIVATE LIQUEFY_DEM_BENCH_DATA="${CMAKE_CURRENT_BINARY_DIR}/data")
target_compile_options(bench_dem PRIVATE -O3)
liquefy_apply_flags(bench_dem)

# Physics side by side with LAMMPS (scripts/validate runs it when `lmp` is installed).
add_executable(dem_side_by_side side_by_side.cpp dense_packing.cpp)
target_link_libraries(dem_side_by_side PRIVATE liquefy::dem)
target_compile_definitions(dem_side_by_side PRIVATE LIQUEFY_DEM_BENCH_DATA="${CMAKE_CURRENT_BINARY_DIR}/data")
liquefy_apply_flags(dem_side_by_side)

# Where a held packing's agitation sits and how fast it decays (docs/dem.md, equilibration).
add_executable(dem_equilibration_probe equilibration_probe.cpp)
target_link_libraries(dem_equilibration_probe PRIVATE liquefy::dem)
liquefy_apply_flags(dem_equilibration_probe)
