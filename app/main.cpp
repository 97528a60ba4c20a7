#include "app/cli/cli.hpp"

int main(int argc, char** argv) { return bc::app::RunCli(argc, argv); }
