#pragma once
// The command line's flags of an options record, derived from its table
// (option_table.hpp): each option with a flag becomes one CLI11 option bound to the
// record's field, its help followed by its range and its default.

#include <charconv>
#include <cstdint>
#include <system_error>

#include <CLI/CLI.hpp>

#include "base/option_table.hpp"
#include "model/instance.hpp"  // InputError

namespace multigoal::cli {

namespace option_flags_detail {
inline std::string help_with_range(const OptionSpec& spec) {
  std::string range = spec.range_text();
  for (std::size_t k = 0; k < spec.choices.size(); ++k)
    range += (k == 0 ? "one of " : ", ") + spec.choices[k];
  return range.empty() ? spec.help : spec.help + " (" + range + ")";
}
}  // namespace option_flags_detail

// Binds the table's flags to `record`, which must outlive the parse.
template <class Record>
void add_option_flags(CLI::App* cmd, const OptionTable<Record>& table, Record& record) {
  using option_flags_detail::help_with_range;
  for (const auto& entry : table.entries()) {
    const OptionSpec& spec = entry.spec;
    if (spec.flag.empty()) continue;
    std::visit(
        [&](auto ref) {
          using T = std::decay_t<decltype(ref)>;
          if constexpr (std::is_same_v<T, bool*>) {
            cmd->add_flag(spec.flag, *ref, help_with_range(spec))->default_str(*ref ? "true" : "false");
          } else if constexpr (std::is_same_v<T, TextField>) {
            // A value the field does not know is a usage error, reported like CLI11's own.
            cmd->add_option_function<std::string>(
                   spec.flag,
                   [ref, flag = spec.first_flag()](const std::string& text) {
                     try {
                       ref.set(text);
                     } catch (const InputError& e) {
                       throw CLI::ValidationError(e.what());  // the message names the option already
                     }
                   },
                   help_with_range(spec))
                ->default_str(ref.get());
          } else if constexpr (std::is_same_v<T, std::uint64_t*>) {
            // strtoull reads "-1" as 2^64 - 1 and clamps 2^64: the text must be a uint64 as written.
            cmd->add_option(spec.flag, *ref, help_with_range(spec))
                ->capture_default_str()
                ->check(CLI::Validator(
                    [](std::string& text) {
                      std::uint64_t value = 0;
                      const auto [end, error] = std::from_chars(text.data(), text.data() + text.size(), value);
                      return error == std::errc() && end == text.data() + text.size()
                                 ? std::string()
                                 : "must be a whole number from 0 to 18446744073709551615, got " + text;
                    },
                    "", "unsigned"));
          } else {
            cmd->add_option(spec.flag, *ref, help_with_range(spec))->capture_default_str();
          }
        },
        entry.field(record));
  }
}

}  // namespace multigoal::cli
