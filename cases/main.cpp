// The granmix program: thin wrapper; the commands live in cases/cli.cpp.
#include "cases/cli.hpp"
int main(int argc, char** argv) { return granmix::cli_main(argc, argv); }
