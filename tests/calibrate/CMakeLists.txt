liquefy_test(NAME calibrate SOURCES test_calibrate.cpp test_metrics.cpp
  DEPS liquefy::calibrate liquefy::lab liquefy::io)
