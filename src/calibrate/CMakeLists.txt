# Automatic calibration (`liquefy calibrate`): parameters of lab cases fitted to targets with
# NLopt's derivative-free bounded optimizers (Debian libnlopt-cxx-dev, found by pkg-config).
find_package(PkgConfig REQUIRED)
pkg_check_modules(NLOPT_CXX REQUIRED IMPORTED_TARGET nlopt_cxx)
liquefy_module(NAME calibrate
  SOURCES spec.cpp evaluation.cpp calibration.cpp
  DEPS liquefy::core liquefy::io liquefy::lab fmt::fmt nlohmann_json::nlohmann_json
       tomlplusplus::tomlplusplus Threads::Threads PkgConfig::NLOPT_CXX Eigen3::Eigen)
