// libFuzzer target: arbitrary bytes as a case file, read by everything that reads case files
// before a run (the runner's `command`, [reduced] and [[check]], and each command's reader:
// lab with its sweeps, continuum, DEM; not calibrate, whose handler reads its case), as
// `liquefy <command> case.toml` reads them.
// Bad input must come out as a liquefy::Error of kind input (or io / numerical for a file the
// case names or a state a reader derives); anything else — another exception, an internal
// error, a crash, a sanitizer report, a hang — is a bug, and the target aborts so libFuzzer
// saves the input. Nothing is computed or written. Run it with scripts/fuzz.
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <string>
#include <typeinfo>
#include <vector>

#include "app/command.hpp"
#include "app/runner.hpp"
#include "continuum/case_reader.hpp"
#include "core/error.hpp"
#include "io/case_file.hpp"

namespace {

using liquefy::Error;
using liquefy::ErrorKind;
using liquefy::io::CaseFile;

[[noreturn]] void bug(const char* what, const std::string& message) {
  std::fprintf(stderr, "case-reader fuzzer: %s: %s\n", what, message.c_str());
  std::abort();
}

// One reader on a fresh parse of the text: the expected failure is a liquefy::Error that is
// not internal.
template <class Read>
void expect_clean(const std::string& text, const std::vector<std::string>& overrides, Read&& read) {
  try {
    CaseFile file = CaseFile::parse(text, "fuzz.toml", overrides);
    read(file);
  } catch (const Error& e) {
    if (e.kind() == ErrorKind::internal) bug("internal error", e.what());
  } catch (const std::exception& e) {
    bug(typeid(e).name(), e.what());
  } catch (...) {
    bug("unknown exception", "");
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  // The [reduced] overrides are strings of the file: `liquefy verify --reduced` applies them,
  // so their parsing is input too.
  std::vector<std::string> reduced;
  expect_clean(text, {}, [&](CaseFile& file) { reduced = liquefy::app::reduced_overrides(file); });
  for (const std::vector<std::string>& overrides : {std::vector<std::string>{}, reduced}) {
    for (const auto& command : liquefy::app::case_commands()) {
      expect_clean(text, overrides, [&](CaseFile& file) {
        // Every command reads a case without a `command` key (the examples' folder names it).
        (void)liquefy::app::read_whole_case(command, file);
        if (command.name == "continuum") {
          // The continuum reads its case in the handler; this is that reader.
          liquefy::io::TableReader continuum_root = file.root();
          (void)liquefy::continuum::read_case(continuum_root);
        }
      });
    }
    if (reduced.empty()) break;
  }
  return 0;
}
