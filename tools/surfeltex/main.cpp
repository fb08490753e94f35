// surfeltex: headless SFL -> SFL texture mapping. Thin dispatcher over the subcommands
// registered in cmd_*.cpp (see command.h).
#include "command.h"

#include "levelset/base/error.h"

#include <algorithm>
#include <cstdlib>
#include <exception>
#include <iostream>
#include <map>

namespace surfeltex::cli {
std::vector<Command>& commands() {
  static std::vector<Command> registry;
  return registry;
}
} // namespace surfeltex::cli

int main(int argc, char** argv) {
  using namespace surfeltex::cli;
  CLI::App app{"surfeltex: texture-map closed surfel (SFL) models via level-set evolution "
               "to a sphere, without meshing"};
  app.require_subcommand(1);
  app.set_version_flag("--version", std::string("surfeltex 0.1.0"));

  std::map<CLI::App*, Runner> runners;
  auto sorted = commands();
  std::stable_sort(sorted.begin(), sorted.end(),
                   [](const Command& a, const Command& b) { return a.name < b.name; });
  for (const Command& command : sorted) {
    CLI::App* sub = app.add_subcommand(command.name, command.help);
    runners[sub] = command.setup(*sub);
  }

  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    // CLI11 prints help/version with exit code 0 and usage errors with non-zero;
    // every usage error is exit 2 by our convention.
    const int code = app.exit(e);
    return code == 0 ? 0 : 2;
  }

  try {
    for (CLI::App* sub : app.get_subcommands()) return runners.at(sub)();
  } catch (const levelset::Error& e) {
    std::cerr << "surfeltex: error: " << e.what() << "\n";
    return e.kind() == levelset::ErrorKind::Usage ? 2 : 1;
  } catch (const std::exception& e) {
    std::cerr << "surfeltex: error: " << e.what() << "\n";
    return 1;
  }
  return 2;
}
