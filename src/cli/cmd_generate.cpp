#include <cstdio>
#include <iostream>
#include <memory>

#include "base/file_write.hpp"
#include "cli/commands.hpp"
#include "cli/option_flags.hpp"
#include "model/instance_families.hpp"
#include "solve/result.hpp"

namespace multigoal::cli {

namespace {

struct GenerateArgs {
  FamilySpec spec;
  std::string out;
};

// `generate FAMILY`: the flags of the options that family takes.
CLI::App* add_family(CLI::App* generate, GenerateArgs& a, Family family, const std::string& description) {
  CLI::App* f = generate->add_subcommand(to_string(family), description);
  f->allow_extras(false);  // the parent allows them (to name a wrong family), a family does not
  const OptionTable<GenerateArgs> flags = OptionTable<GenerateArgs>().nested(
      &GenerateArgs::spec, family_spec_option_table(), "", FlagFilter::only(family_option_keys(family)));
  add_option_flags(f, flags, a);  // binds to `a`: the table may go
  f->add_option("--out", a.out, "Write the instance here (default: stdout)");
  return f;
}

}  // namespace

Action register_generate(CLI::App& root) {
  auto args = std::make_shared<GenerateArgs>();
  CLI::App* cmd = root.add_subcommand(
      "generate", "A generated instance (lattice, lines, random, ring): valid, reachable, seeded, with a t_final rule");
  // A family is checked in the action, so that a wrong one gets a message naming it.
  cmd->require_subcommand(0, 1);
  cmd->allow_extras();

  CLI::App* lattice = add_family(cmd, *args, Family::Lattice, "rows x cols points on a square grid");
  CLI::App* lines = add_family(cmd, *args, Family::Lines, "Straight lines of evenly spaced points, random directions");
  CLI::App* random = add_family(cmd, *args, Family::Random, "Points uniform in an annulus sector around the shoulder");
  CLI::App* ring = add_family(cmd, *args, Family::Ring, "Points evenly on a circle");

  return [args, cmd, lattice, lines, random, ring]() {
    FamilySpec& spec = args->spec;
    if (!(lattice->parsed() || lines->parsed() || random->parsed() || ring->parsed())) {
      const auto extra = cmd->remaining();
      if (extra.empty()) throw InputError("generate: give a family: lattice, lines, random or ring");
      family_from_string(extra.front());  // throws, naming the families
    }
    if (!cmd->remaining().empty()) throw InputError("generate: unexpected argument '" + cmd->remaining().front() + "'");
    spec.family = lattice->parsed() ? Family::Lattice
                  : lines->parsed() ? Family::Lines
                  : random->parsed() ? Family::Random
                  : Family::Ring;
    if (!args->out.empty()) check_output_file(args->out);
    const Instance instance = generate_instance(spec);
    const nlohmann::json j = generated_instance_json(instance, spec);
    if (args->out.empty()) {
      std::cout << j.dump(1) << '\n';
    } else {
      write_json_file_or_rescue(args->out, j);
      std::printf("%s: %zu waypoints, t_final %g s -> %s\n", instance.name.c_str(), instance.waypoints.size(),
                  instance.t_final, args->out.c_str());
    }
    return kExitSolved;
  };
}

}  // namespace multigoal::cli
