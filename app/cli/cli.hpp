#pragma once
namespace granmix {
// Parses the command line and runs a command. Exit codes: 0 success, 1 a run failed, 2 bad input.
int cli_main(int argc, char** argv);
}  // namespace granmix
