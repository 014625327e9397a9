// The `vsl` binary: everything it does lives in service/cli.cpp.
#include "service/cli.hpp"

int main(int argc, char** argv) {
    // No OpenMP settings here: libgomp reads OMP_WAIT_POLICY and GOMP_SPINCOUNT before main()
    // runs, so a setenv here has no effect (an earlier PASSIVE here never took). Its default
    // suits the workers: threads spin a while at a barrier, then sleep, and spin only 1000 polls
    // when there are more threads than CPUs.
    return vsl::service::cli_main(argc, argv);
}
