#pragma once
// `liquefy dem` case files: the [sample], [contact], [engine], [protocol] and [output]
// tables mapped onto a RunConfig, every key validated with its unit in the name where the
// file uses other than SI (mm, kPa).

#include "dem/run.hpp"
#include "io/case_file.hpp"

namespace liquefy::dem {

RunConfig read_run_config(io::TableReader root);

}  // namespace liquefy::dem
