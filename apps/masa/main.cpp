#include "command_registry.hpp"

int main(int argc, char** argv) { return masa::cli::run_cli(argc, argv); }
