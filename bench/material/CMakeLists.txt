add_executable(bench_material bench_material.cpp)
target_link_libraries(bench_material PRIVATE liquefy::material benchmark::benchmark
  benchmark::benchmark_main)
liquefy_apply_flags(bench_material)

# Sub-stepping study near the apex (docs/material.md, "Sub-stepping near the apex").
add_executable(substep_study substep_study.cpp)
target_link_libraries(substep_study PRIVATE liquefy::material)
liquefy_apply_flags(substep_study)

# Local error of a cutting-plane sub-increment against the stiffness of the back-stress update
# (docs/material.md, "Local error of a sub-increment").
add_executable(stiffness_probe stiffness_probe.cpp)
target_link_libraries(stiffness_probe PRIVATE liquefy::material)
liquefy_apply_flags(stiffness_probe)

# Bitwise fingerprint of the update on the bench workloads (before/after checks of kernel
# optimisations that must not change results).
add_executable(state_hash state_hash.cpp)
target_link_libraries(state_hash PRIVATE liquefy::material liquefy::io)
liquefy_apply_flags(state_hash)

add_executable(triaxial_probe triaxial_probe.cpp)
target_link_libraries(triaxial_probe PRIVATE liquefy::material)
liquefy_apply_flags(triaxial_probe)

# Open-loop path error of option sets on the recorded cyclic histories against an accurate
# reference (docs/material.md, "Open-loop path error (bench histories)").
add_executable(path_error path_error.cpp)
target_link_libraries(path_error PRIVATE liquefy::material)
liquefy_apply_flags(path_error)
