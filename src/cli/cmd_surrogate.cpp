// placeholder: being written
#include "commands.hpp"
namespace multigoal::cli {
Action register_surrogate(CLI::App& root) {
  root.add_subcommand("surrogate", "(not yet built)");
  return [] { return kExitInternal; };
}
}  // namespace multigoal::cli
