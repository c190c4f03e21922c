liquefy_test(NAME core SOURCES test_sym3.cpp test_error.cpp test_progress.cpp DEPS liquefy::core)
