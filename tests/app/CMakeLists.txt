# test_app has its own main (test_main.cpp): it doubles as the child process of the SIGINT
# test. The CLI tests run the real liquefy executable, so it is built first.
liquefy_test(NAME app
  SOURCES test_main.cpp support.cpp test_runner.cpp test_signal.cpp
  DEPS liquefy::app liquefy::io nlohmann_json::nlohmann_json)
add_dependencies(test_app liquefy)
