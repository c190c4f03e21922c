liquefy_module(NAME io
  SOURCES case_file.cpp csv.cpp run_manifest.cpp check.cpp vtk.cpp
  DEPS liquefy::core tomlplusplus::tomlplusplus nlohmann_json::nlohmann_json fmt::fmt)
