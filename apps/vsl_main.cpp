// The `vsl` binary: everything it does lives in service/cli.cpp.
#include "service/cli.hpp"

#include <cstdlib>

int main(int argc, char** argv) {
    // OpenMP threads sleep at barriers instead of spinning: workers share hosts, and a spinning
    // thread whose partner is descheduled wastes its core (the bench measured 2 threads slower
    // than 1 under load when spinning). Set before the first parallel region; a user's value wins.
    setenv("OMP_WAIT_POLICY", "PASSIVE", 0);
    return vsl::service::cli_main(argc, argv);
}
