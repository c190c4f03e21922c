liquefy_test(NAME continuum
  SOURCES test_grid.cpp test_kernel.cpp test_motion.cpp test_verification.cpp test_single_zone.cpp test_parallel.cpp test_collapse.cpp test_slope_case.cpp test_drift.cpp test_slope_restart.cpp test_porosity.cpp test_lab_reference.cpp test_element_case_keys.cpp test_material_front_door.cpp test_zone_state.cpp test_study.cpp
  DEPS liquefy::continuum liquefy::lab)
