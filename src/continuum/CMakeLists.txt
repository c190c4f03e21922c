liquefy_module(NAME continuum
  SOURCES grid.cpp kernel.cpp model.cpp motion.cpp slope_case.cpp
  DEPS liquefy::core liquefy::material liquefy::io OpenMP::OpenMP_CXX fmt::fmt)
