liquefy_test(NAME lab SOURCES test_control.cpp test_protocols.cpp test_metrics.cpp
  DEPS liquefy::lab)
