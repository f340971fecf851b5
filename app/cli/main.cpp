// The granmix program: thin wrapper; the commands live in app/cli/cli.cpp.
#include "app/cli/cli.hpp"
int main(int argc, char** argv) { return granmix::cli_main(argc, argv); }
