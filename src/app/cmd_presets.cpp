// `liquefy presets [NAME] [--markdown]`: the SANISAND(-Sf) presets and their parameters,
// printed from the material library's one description table (material/sanisand_table.hpp).
#include <CLI/CLI.hpp>

#include <iostream>
#include <memory>
#include <string>

#include "app/command.hpp"
#include "app/runner.hpp"
#include "material/sanisand_table.hpp"

namespace liquefy::app {
namespace {

const Registrar registrar{FreeCommand{
    .name = "presets",
    .description = "list the SANISAND(-Sf) material presets, or print one with every parameter",
    .setup =
        [](CLI::App& sub, int& exit_code) {
          struct Options {
            std::string name;
            bool markdown = false;
          };
          auto options = std::make_shared<Options>();
          sub.add_option("name", options->name,
                         "preset to print (ottawa-f65, toyoura, toyoura-dm04)");
          sub.add_flag("--markdown", options->markdown,
                       "print the parameter and preset tables of docs/material.md");
          sub.callback([options, &exit_code] {
            try {
              if (options->markdown) {
                std::cout << material::sanisand_markdown_tables();
              } else if (options->name.empty()) {
                std::cout << material::presets_listing();
              } else {
                std::cout << material::preset_description(options->name);
              }
              exit_code = kExitOk;
            } catch (...) {
              exit_code = report_current_exception(std::cerr);
            }
          });
        },
}};

}  // namespace
}  // namespace liquefy::app
