#include "cases/cli.hpp"
#include <CLI/CLI.hpp>
namespace granmix {
int cli_main(int argc, char** argv) {
  CLI::App app{"granmix"};
  CLI11_PARSE(app, argc, argv);
  return 0;
}
}  // namespace granmix
