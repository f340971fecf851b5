// The program's version and the git commit it was built from (generated at configure time into
// the build folder, so a new commit recompiles one file, not the whole app library).
#pragma once
namespace granmix {
const char* version_string();  // e.g. "0.1.0"
const char* git_commit();      // short hash, or "unknown"
}  // namespace granmix
