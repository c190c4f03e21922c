liquefy_test(NAME io
  SOURCES test_case_file.cpp test_csv.cpp test_run_manifest.cpp test_check.cpp test_vtk.cpp
  DEPS liquefy::io nlohmann_json::nlohmann_json)
