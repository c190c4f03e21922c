// The app tests' own main: besides running the tests it has a child mode,
//   test_app --child-run CASE.toml OUT_DIR   (or --child-run-embedded: no exit on a late repeat)
// that runs CASE through the test-only "series" command exactly like `liquefy series` would,
// so the SIGINT test can interrupt a real separate process.
#include <gtest/gtest.h>

#include <cstring>
#include <iostream>

#include "core/cancel.hpp"
#include "support.hpp"

int main(int argc, char** argv) {
  if (argc == 4 && (std::strcmp(argv[1], "--child-run") == 0 ||
                    std::strcmp(argv[1], "--child-run-embedded") == 0)) {
    // --child-run-embedded: as an embedding interpreter runs a case (Python's scope).
    if (std::strcmp(argv[1], "--child-run-embedded") == 0)
      liquefy::cancel::set_exit_on_repeat(false);
    const liquefy::app::CaseCommand command = liquefy::app::testing::series_command();
    liquefy::app::CaseRunRequest request{.case_file = argv[2], .out_dir = argv[3], .quiet = true};
    return liquefy::app::run_case(command, request, std::cout, std::cerr).exit_code;
  }
  // Registered here, in the test binary only, so verify and the CLI wiring can find it.
  liquefy::app::register_case_command(liquefy::app::testing::series_command());
  ::testing::InitGoogleTest(&argc, argv);
  return RUN_ALL_TESTS();
}
