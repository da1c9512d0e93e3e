#pragma once
// Subcommands of `ropetrack` register themselves: each lives in tools/commands/src/commands/<name>.cpp and
// defines one static CommandRegistration. Adding a command touches no other file.
#include <functional>
#include <string>
#include <vector>

namespace CLI {
class App;
}

namespace ropetrack::commands {

/// `setup` adds the command's flags to `sub` and returns the action to run when it is chosen.
/// The action returns the process exit status; it may throw std::exception (reported as
/// "ropetrack NAME: error: ..." with exit status 1).
using CommandAction = std::function<int()>;
using CommandSetup = std::function<CommandAction(CLI::App& sub)>;

struct CommandInfo {
  std::string name;
  std::string help;
  CommandSetup setup;
};

std::vector<CommandInfo>& command_registry();

struct CommandRegistration {
  CommandRegistration(std::string name, std::string help, CommandSetup setup) {
    command_registry().push_back({std::move(name), std::move(help), std::move(setup)});
  }
};

/// Benchmarks of `ropetrack bench` register the same way (tools/src/bench/<stage>.cpp).
struct BenchOptions {
  int frames = 300;  ///< frames (or repetitions) to time
  std::string scene;  ///< synthetic scene to use; empty: the benchmark's default
  bool json = false;  ///< print JSON instead of a table
  bool grippers = false;  ///< tracker: the scene's hands as the robot's grippers (docs/design.md "Grippers")
};
/// Rows of a timing table: name, median ms, p99 ms, and free-form extra columns.
struct BenchRow {
  std::string name;
  double median_ms = 0;
  double p99_ms = 0;
  std::string note;
};
struct BenchInfo {
  std::string name;
  std::string help;
  std::function<std::vector<BenchRow>(const BenchOptions&)> run;
};
std::vector<BenchInfo>& bench_registry();
struct BenchRegistration {
  BenchRegistration(std::string name, std::string help, std::function<std::vector<BenchRow>(const BenchOptions&)> run) {
    bench_registry().push_back({std::move(name), std::move(help), std::move(run)});
  }
};

}  // namespace ropetrack::commands
