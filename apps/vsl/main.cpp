// The `vsl` binary: apps/vsl/cli.cpp parses the command line, one file per command group.
#include "apps/vsl/cli.hpp"

int main(int argc, char** argv) {
    // No OpenMP settings here: libgomp reads OMP_WAIT_POLICY and GOMP_SPINCOUNT before main()
    // runs, so a setenv here has no effect (an earlier PASSIVE here never took). Its default
    // suits the workers: threads spin a while at a barrier, then sleep, and spin only 1000 polls
    // when there are more threads than CPUs.
    return vsl::cli::cli_main(argc, argv);
}
