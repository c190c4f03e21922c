liquefy_test(NAME continuum
  SOURCES test_grid.cpp test_kernel.cpp test_motion.cpp test_verification.cpp test_single_zone.cpp test_parallel.cpp test_collapse.cpp test_slope_case.cpp test_drift.cpp test_slope_restart.cpp test_porosity.cpp test_lab_reference.cpp test_element_case_keys.cpp test_material_front_door.cpp test_zone_state.cpp test_study.cpp
  DEPS liquefy::continuum liquefy::lab)

# A study's figures render (the small study of data/study_figures.toml, then `liquefy plot`).
add_test(NAME continuum.study_figures
  COMMAND /bin/bash ${CMAKE_CURRENT_SOURCE_DIR}/study_figures.sh $<TARGET_FILE:liquefy>
          ${CMAKE_CURRENT_BINARY_DIR}/study-figures)
set_tests_properties(continuum.study_figures PROPERTIES LABELS continuum TIMEOUT 300
  ENVIRONMENT "PYTHONDONTWRITEBYTECODE=1;MPLBACKEND=Agg")

# The reduced LEAP study bit for bit against its recorded results (speed work changes no result).
add_test(NAME continuum.leap_reduced_bitwise
  COMMAND /bin/bash ${CMAKE_CURRENT_SOURCE_DIR}/leap_bitwise.sh $<TARGET_FILE:liquefy>
          ${CMAKE_CURRENT_BINARY_DIR}/leap-reduced-bitwise)
set_tests_properties(continuum.leap_reduced_bitwise PROPERTIES LABELS continuum TIMEOUT 300)
