liquefy_test(NAME continuum
  SOURCES test_grid.cpp test_kernel.cpp test_motion.cpp test_verification.cpp
  DEPS liquefy::continuum)
