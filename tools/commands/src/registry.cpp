#include "command.hpp"

namespace ropetrack::commands {
std::vector<CommandInfo>& command_registry() {
  static std::vector<CommandInfo> registry;
  return registry;
}
std::vector<BenchInfo>& bench_registry() {
  static std::vector<BenchInfo> registry;
  return registry;
}
}  // namespace ropetrack::commands
