# test_app has its own main (test_main.cpp): it doubles as the child process of the SIGINT
# test. The CLI and plot tests run the real liquefy executable, so it is built first.
liquefy_test(NAME app
  SOURCES test_main.cpp support.cpp test_runner.cpp test_signal.cpp test_cli.cpp test_plot.cpp test_lab_cli.cpp
  DEPS liquefy::app liquefy::io liquefy::dem nlohmann_json::nlohmann_json)
add_dependencies(test_app liquefy)
target_compile_definitions(test_app PRIVATE LIQUEFY_EXECUTABLE="$<TARGET_FILE:liquefy>")

# The plotting helpers' own unit tests, with the interpreter `liquefy plot` uses.
add_test(NAME app.python COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/test_liquefy_plot.py)
set_tests_properties(app.python PROPERTIES LABELS app SKIP_RETURN_CODE 77 TIMEOUT 120
  ENVIRONMENT "PYTHONDONTWRITEBYTECODE=1;MPLBACKEND=Agg")

# Every example runs at its reduced size (its [reduced] overrides) with its checks.
# `ctest -L examples` runs only these; `ctest -LE examples` skips them.
file(GLOB LIQUEFY_EXAMPLES CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/examples/*/*.toml)
foreach(example ${LIQUEFY_EXAMPLES})
  get_filename_component(stem ${example} NAME_WE)
  get_filename_component(folder ${example} DIRECTORY)
  get_filename_component(folder ${folder} NAME)
  # verify names each run <folder>-<case>, so all examples can share one root.
  add_test(NAME example.${folder}.${stem}
    COMMAND liquefy verify --reduced ${example} --out ${PROJECT_BINARY_DIR}/example-runs --quiet
    WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
  set_tests_properties(example.${folder}.${stem} PROPERTIES LABELS examples TIMEOUT 600)
endforeach()
