// placeholder: being written
#include "commands.hpp"
namespace multigoal::cli {
Action register_bonmin(CLI::App& root) {
  root.add_subcommand("bonmin", "(not yet built)");
  return [] { return kExitInternal; };
}
}  // namespace multigoal::cli
