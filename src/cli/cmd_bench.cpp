// placeholder: being written
#include "commands.hpp"
namespace multigoal::cli {
Action register_bench(CLI::App& root) {
  root.add_subcommand("bench", "(not yet built)");
  return [] { return kExitInternal; };
}
}  // namespace multigoal::cli
