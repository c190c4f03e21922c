liquefy_module(NAME continuum
  SOURCES grid.cpp kernel.cpp model.cpp motion.cpp case_reader.cpp checkpoint.cpp recorders.cpp
          stage_runner.cpp slope_case.cpp study.cpp
  DEPS liquefy::core liquefy::material liquefy::io OpenMP::OpenMP_CXX fmt::fmt
       nlohmann_json::nlohmann_json)
