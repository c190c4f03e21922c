#include "app/command.hpp"

#include <algorithm>

namespace liquefy::app {
namespace {
// Function-local statics: registrars in other translation units run during static
// initialisation, in an order the language leaves unspecified.
std::vector<CaseCommand>& case_registry() {
  static std::vector<CaseCommand> commands;
  return commands;
}
std::vector<FreeCommand>& free_registry() {
  static std::vector<FreeCommand> commands;
  return commands;
}

// Kept sorted by name so `--help` lists commands in a stable order whatever the link order.
template <class Command>
void insert_sorted(std::vector<Command>& commands, Command command) {
  auto at =
      std::lower_bound(commands.begin(), commands.end(), command.name,
                       [](const Command& c, const std::string& name) { return c.name < name; });
  commands.insert(at, std::move(command));
}
}  // namespace

void register_case_command(CaseCommand command) {
  insert_sorted(case_registry(), std::move(command));
}
void register_free_command(FreeCommand command) {
  insert_sorted(free_registry(), std::move(command));
}
const std::vector<CaseCommand>& case_commands() {
  return case_registry();
}
const std::vector<FreeCommand>& free_commands() {
  return free_registry();
}

}  // namespace liquefy::app
