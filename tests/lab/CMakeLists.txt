liquefy_test(NAME lab SOURCES test_control.cpp test_protocols.cpp test_metrics.cpp test_case.cpp
  test_mohr_coulomb_lab.cpp test_history.cpp test_output.cpp
  DEPS liquefy::lab nlohmann_json::nlohmann_json)
