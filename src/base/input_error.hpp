#pragma once
// Bad input from a user: an unreadable file, a malformed instance, a bad option. The
// command line turns it into exit code 2 with what() on stderr. It sits at the bottom of
// the layers so that anything may throw it without depending on the domain model.

#include <stdexcept>

namespace multigoal {

class InputError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

}  // namespace multigoal
