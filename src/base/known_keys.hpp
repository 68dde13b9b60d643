#pragma once
// Refusing the keys a reader does not know, so that a typo in an input file is an error
// that names it, not a value silently left at its default.

#include <initializer_list>
#include <string>
#include <string_view>

#include <nlohmann/json.hpp>

namespace multigoal {

// The key of `known` a typo most likely meant: within edit distance 2 and nearer than the
// typo is long; nullptr when none is.
const char* nearest_key(std::string_view key, std::initializer_list<const char*> known);

// Throws InputError "<prefix><key>: unknown key (did you mean "x"?)", or "... (expected
// a, b, c)" when no known key is near, for the first key of `object` not in `known`.
void reject_unknown_keys(const nlohmann::json& object, std::initializer_list<const char*> known,
                         const std::string& prefix);

}  // namespace multigoal
