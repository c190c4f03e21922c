liquefy_test(NAME dem SOURCES test_contact_law.cpp test_protocol.cpp test_vtk_output.cpp test_measures.cpp
  test_signal.cpp test_pair_kernel.cpp test_long_rate_control.cpp test_columns.cpp DEPS liquefy::dem)
# The Ctrl-C test interrupts the real executable in a child process.
add_dependencies(test_dem liquefy)
target_compile_definitions(test_dem PRIVATE LIQUEFY_EXECUTABLE="$<TARGET_FILE:liquefy>"
  LIQUEFY_EXAMPLES_DIR="${PROJECT_SOURCE_DIR}/examples")
add_test(NAME dem.prepare_samples_resume
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/test_prepare_samples_resume.sh
          ${PROJECT_SOURCE_DIR}/bench/dem/prepare_samples.sh)
