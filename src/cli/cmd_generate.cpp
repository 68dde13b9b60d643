// placeholder: being written
#include "commands.hpp"
namespace multigoal::cli {
Action register_generate(CLI::App& root) {
  root.add_subcommand("generate", "(not yet built)");
  return [] { return kExitInternal; };
}
}  // namespace multigoal::cli
