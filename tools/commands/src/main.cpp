// ropetrack: one tool, one subcommand per workflow. Thin: flags in, library calls out.
#include <CLI/CLI.hpp>

#include <cstdio>
#include <exception>
#include <iostream>
#include <algorithm>
#include <map>

#include "command.hpp"
#include "ropetrack/estimator/printable.hpp"

int main(int argc, char** argv) {
  using ropetrack::commands::command_registry;
  using ropetrack::commands::CommandAction;
  using ropetrack::commands::CommandInfo;
  CLI::App app{"ropetrack: real-time rope state estimation (RGB-D, SPR, Bullet)"};
  app.require_subcommand(1);
  app.set_version_flag("--version", std::string("ropetrack ") + ROPETRACK_VERSION);
  std::map<std::string, CommandAction> actions;
  auto& commands = command_registry();
  std::sort(commands.begin(), commands.end(),
            [](const CommandInfo& a, const CommandInfo& b) { return a.name < b.name; });
  for (auto& command : commands) {
    CLI::App* sub = app.add_subcommand(command.name, command.help);
    actions[command.name] = command.setup(*sub);
  }
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e);
  }
  for (auto* sub : app.get_subcommands()) {
    try {
      return actions.at(sub->get_name())();
    } catch (const std::exception& e) {
      std::cerr << "ropetrack " << sub->get_name() << ": error: " << ropetrack::escape_control_bytes(e.what()) << "\n";
      return 1;
    }
  }
  return 1;
}
