#pragma once
// Writing output files so that nothing is lost and nothing else is replaced.
//
// Destinations are checked before any work (a long search must not end in "cannot
// write"); the text then goes to a temporary file beside the target (named by the
// process, so two processes writing one target do not share it) and is renamed over it,
// which POSIX makes atomic, so a reader or a crash never sees half a file. The rename
// never replaces anything but a regular file: a device, a folder or a pipe named as an
// output is refused. A symbolic link is followed and its target written.

#include <string>

namespace multigoal {

// Throws InputError naming `path` unless it can be written as a file: its folder exists
// and is writable, and `path` is absent or a regular file (or a link to one).
void check_output_file(const std::string& path);
// Throws InputError unless `dir` is a writable folder, or absent with the nearest
// existing ancestor a writable folder (it is created when written).
void check_output_dir(const std::string& dir);

// Throws InputError "cannot read <what> '<path>': <why>" unless `path` is a file this
// process can open for reading (a missing path, a folder or a permission is named).
void check_input_file(const std::string& path, const std::string& what);

// Throws InputError naming `path` when it cannot be written; `path` is then unchanged.
void write_file_atomically(const std::string& path, const std::string& text);

// Writes `text` to `path`; when that fails, writes it to a rescue file instead (in the
// working folder, else the temporary folder) and throws InputError whose message says
// why `path` failed and where the text is. Only a failure of both loses the text.
void write_file_or_rescue(const std::string& path, const std::string& text);

}  // namespace multigoal
