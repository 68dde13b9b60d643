#pragma once
// What built this binary: the project's version and the git commit of its sources
// ("-dirty" when tracked files had changes; "unknown" outside a git checkout). Every
// result, history and --version carries them, so that a number can be traced to code.

namespace multigoal {

const char* build_version();
const char* build_commit();

}  // namespace multigoal
