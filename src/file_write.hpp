#pragma once
// Writing a whole file so that a reader, or a crash, never sees half of it: the text goes
// to a temporary file beside the target (named by the process, so two processes writing
// one target do not share it) and is then renamed over it, which POSIX makes atomic.

#include <string>

namespace multigoal {

// Throws InputError naming `path` when it cannot be written.
void write_file_atomically(const std::string& path, const std::string& text);

}  // namespace multigoal
