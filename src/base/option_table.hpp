#pragma once
// Options kept as data: each options record (NlpOptions, MultistartOptions, ...) is
// described once, by a table of its options (JSON key, command-line flag, range, help).
// Validation of the ranges, the record's to_json and the command line's flags and help
// (src/cli/option_flags.hpp) all read that table, so an option cannot be added, renamed
// or given a range in one place and forgotten in another. What a table cannot say,
// relations between options or with the instance, stays in the record's validate().

#include <cstdint>
#include <functional>
#include <limits>
#include <stdexcept>
#include <string>
#include <utility>
#include <variant>
#include <vector>

#include <nlohmann/json.hpp>

namespace multigoal {

// A value the record keeps as something other than a number, flag or string (an enum, a
// set of switches), read and written as text. `set` throws InputError on a value it does
// not know.
struct TextField {
  std::function<std::string()> get;
  std::function<void(const std::string&)> set;
};

// Where an option's value lives in one record.
using FieldRef = std::variant<int*, long*, std::uint64_t*, double*, bool*, std::string*, TextField>;

struct OptionSpec {
  std::string key;   // JSON key, and the option's name in messages ("mesh.tolerance" when nested)
  std::string flag;  // command-line flag in CLI11's syntax ("--mesh-tol", "--improve,!--paper-only");
                     // empty: not on the command line (set by the method that composes it)
  std::string help;
  // Numbers: accepted when in the range (an end excluded when open); also 0 when
  // zero_means says what 0 stands for ("none", "all cores").
  double min = -std::numeric_limits<double>::infinity();
  double max = std::numeric_limits<double>::infinity();
  bool min_open = false, max_open = false;
  std::string zero_means;
  std::vector<std::string> choices;  // strings and text fields: the accepted values (empty: any)

  // "[1, 64]", "(0, 1]", ">= 0", "> 0", or "" without a range; with "; 0: none" after it.
  std::string range_text() const;
  // The flag's first name, e.g. "--improve" for "--improve,!--paper-only" ("" when none).
  std::string first_flag() const;
  // "starts (--ls-starts)": how messages name the option.
  std::string display_name() const;
};

// Throws InputError naming the option when `value` is out of the spec's range.
void check_number(const OptionSpec& spec, double value);
// Throws InputError naming the option when `value` is not one of the spec's choices.
void check_choice(const OptionSpec& spec, const std::string& value);

namespace option_range {
struct Range {
  double min, max;
  bool min_open = false, max_open = false;
};
inline Range closed(double lo, double hi) { return {lo, hi}; }
inline Range at_least(double lo) { return {lo, std::numeric_limits<double>::infinity()}; }
inline Range above(double lo) { return {lo, std::numeric_limits<double>::infinity(), true}; }
inline Range open_closed(double lo, double hi) { return {lo, hi, true, false}; }
inline Range closed_open(double lo, double hi) { return {lo, hi, false, true}; }
inline Range open(double lo, double hi) { return {lo, hi, true, true}; }
inline Range any() { return {-std::numeric_limits<double>::infinity(), std::numeric_limits<double>::infinity()}; }
}  // namespace option_range

// The non-template parts, shared by every table (option_table.cpp).
namespace option_table_detail {
[[noreturn]] void throw_unknown_choice(const std::string& option, const std::string& text,
                                       const std::vector<std::string>& choices);
void check(const OptionSpec& spec, const FieldRef& field);
nlohmann::json value_json(const FieldRef& field);
void put(nlohmann::json& j, const std::string& dotted_key, nlohmann::json value);
// The value at a dotted key, or null when `j` has none.
const nlohmann::json* find(const nlohmann::json& j, const std::string& dotted_key);
// Sets the field from a JSON value of its type; throws InputError naming the option.
void set(const OptionSpec& spec, const FieldRef& field, const nlohmann::json& value);
// Throws InputError unless `j` is an object whose every leaf (objects are descended into)
// has one of the dotted `keys`.
void check_keys(const nlohmann::json& j, const std::vector<std::string>& keys);
}  // namespace option_table_detail

// Which flags of a nested record reach the command line, by key.
struct FlagFilter {
  std::vector<std::string> keys;
  bool listed_only = false;  // true: only `keys`; false: all but `keys`
  static FlagFilter all() { return {}; }
  static FlagFilter except(std::vector<std::string> keys) { return {std::move(keys), false}; }
  static FlagFilter only(std::vector<std::string> keys) { return {std::move(keys), true}; }
  static FlagFilter none() { return {{}, true}; }
  bool keeps(const std::string& key) const {
    bool listed = false;
    for (const auto& k : keys) listed = listed || k == key;
    return listed == listed_only;
  }
};

template <class Record>
class OptionTable {
 public:
  struct Entry {
    OptionSpec spec;
    std::function<FieldRef(Record&)> field;
  };
  using Range = option_range::Range;

  // A number (int, long, std::uint64_t or double member) with its range.
  template <class T>
  OptionTable& number(std::string key, std::string flag, T Record::*member, Range range, std::string help,
                      std::string zero_means = {}) {
    OptionSpec spec{std::move(key), std::move(flag), std::move(help), range.min, range.max,
                    range.min_open, range.max_open, std::move(zero_means), {}};
    entries_.push_back({std::move(spec), [member](Record& r) -> FieldRef { return &(r.*member); }});
    return *this;
  }
  OptionTable& flag(std::string key, std::string flag, bool Record::*member, std::string help) {
    entries_.push_back({plain(std::move(key), std::move(flag), std::move(help)),
                        [member](Record& r) -> FieldRef { return &(r.*member); }});
    return *this;
  }
  // A string member; `choices` empty: any value (the record's validate() checks it).
  OptionTable& text(std::string key, std::string flag, std::string Record::*member, std::string help,
                    std::vector<std::string> choices = {}) {
    OptionSpec spec = plain(std::move(key), std::move(flag), std::move(help));
    spec.choices = std::move(choices);
    entries_.push_back({std::move(spec), [member](Record& r) -> FieldRef { return &(r.*member); }});
    return *this;
  }
  // An enum member, named on the command line and in JSON by `names`.
  template <class E>
  OptionTable& choice(std::string key, std::string flag, E Record::*member,
                      std::vector<std::pair<std::string, E>> names, std::string help) {
    OptionSpec spec = plain(std::move(key), std::move(flag), std::move(help));
    for (const auto& [name, value] : names) spec.choices.push_back(name);
    const std::string option = spec.display_name();
    entries_.push_back({spec, [member, names, option, choices = spec.choices](Record& r) -> FieldRef {
                          E* value = &(r.*member);
                          return TextField{[value, names] {
                                             for (const auto& [name, v] : names)
                                               if (v == *value) return name;
                                             return std::string("?");
                                           },
                                           [value, names, option, choices](const std::string& text) {
                                             for (const auto& [name, v] : names)
                                               if (name == text) {
                                                 *value = v;
                                                 return;
                                               }
                                             option_table_detail::throw_unknown_choice(option, text, choices);
                                           }};
                        }});
    return *this;
  }
  // A value kept in another form (`get` and `set` act on the record).
  OptionTable& custom(std::string key, std::string flag, std::function<std::string(const Record&)> get,
                      std::function<void(Record&, const std::string&)> set, std::string help) {
    entries_.push_back({plain(std::move(key), std::move(flag), std::move(help)), [get, set](Record& r) -> FieldRef {
                          Record* record = &r;
                          return TextField{[get, record] { return get(*record); },
                                           [set, record](const std::string& text) { set(*record, text); }};
                        }});
    return *this;
  }
  // Every option of a member record. JSON: under `json_key`, or beside this record's own
  // keys when it is empty. Command line: the member's flags that `flags` keeps; the others
  // are set by this record's method, not by the user.
  template <class Sub>
  OptionTable& nested(Sub Record::*member, const OptionTable<Sub>& table, const std::string& json_key,
                      const FlagFilter& flags = FlagFilter::all()) {
    for (const auto& e : table.entries()) {
      OptionSpec spec = e.spec;
      if (!flags.keeps(spec.key)) spec.flag.clear();
      if (!json_key.empty()) spec.key = json_key + "." + spec.key;
      auto inner = e.field;
      entries_.push_back({std::move(spec), [member, inner](Record& r) -> FieldRef { return inner(r.*member); }});
    }
    return *this;
  }

  // A member described by another table's spec (the same key, flag, range and help).
  template <class T>
  OptionTable& same_as(const OptionSpec& spec, T Record::*member) {
    entries_.push_back({spec, [member](Record& r) -> FieldRef { return &(r.*member); }});
    return *this;
  }

  const std::vector<Entry>& entries() const { return entries_; }
  // The spec of `key`; throws std::out_of_range when the table has none.
  const OptionSpec& spec(const std::string& key) const {
    for (const auto& e : entries_)
      if (e.spec.key == key) return e.spec;
    throw std::out_of_range("no option '" + key + "' in the table");
  }

  // Every number in its range and every string among its choices; throws InputError
  // naming the first option that is not.
  void validate(const Record& record) const { validate(record, [](const std::string&) { return true; }); }
  // The same for the options whose key `applies` accepts (a record whose options depend
  // on one of its values, as a family's do).
  void validate(const Record& record, const std::function<bool(const std::string&)>& applies) const {
    Record& r = const_cast<Record&>(record);  // only read
    for (const auto& e : entries_)
      if (applies(e.spec.key)) option_table_detail::check(e.spec, e.field(r));
  }
  // {key: value}, nested keys ("mesh.tolerance") as objects.
  nlohmann::json to_json(const Record& record) const {
    Record& r = const_cast<Record&>(record);  // only read
    nlohmann::json j = nlohmann::json::object();
    for (const auto& e : entries_)
      option_table_detail::put(j, e.spec.key, option_table_detail::value_json(e.field(r)));
    return j;
  }
  // The inverse of to_json: every option `j` names is set (the others keep their values),
  // then the ranges are checked. A key the table does not have is refused (InputError), as
  // a typo would otherwise leave an option at its default unseen.
  void from_json(Record& record, const nlohmann::json& j) const {
    std::vector<std::string> keys;
    for (const auto& e : entries_) keys.push_back(e.spec.key);
    option_table_detail::check_keys(j, keys);
    for (const auto& e : entries_)
      if (const nlohmann::json* v = option_table_detail::find(j, e.spec.key))
        option_table_detail::set(e.spec, e.field(record), *v);
    validate(record);
  }

 private:
  static OptionSpec plain(std::string key, std::string flag, std::string help) {
    OptionSpec spec;
    spec.key = std::move(key);
    spec.flag = std::move(flag);
    spec.help = std::move(help);
    return spec;
  }
  std::vector<Entry> entries_;
};


}  // namespace multigoal
