liquefy_module(NAME continuum
  SOURCES grid.cpp kernel.cpp model.cpp motion.cpp
  DEPS liquefy::core liquefy::material OpenMP::OpenMP_CXX fmt::fmt)
