// placeholder: being written
#include "commands.hpp"
namespace multigoal::cli {
Action register_bnb(CLI::App& root) {
  root.add_subcommand("bnb", "(not yet built)");
  return [] { return kExitInternal; };
}
}  // namespace multigoal::cli
