// Catch2's main for the tests against a real Slurm: without one (no controller answers, no node
// is up) every test exits 77, which ctest reports as skipped (SKIP_RETURN_CODE), never as passed;
// with VSL_REQUIRE_SLURM=1 (CI, after scripts/slurm_local.sh started one) it fails instead.
#define CATCH_CONFIG_RUNNER
#include "service/slurm/command.hpp"

#include <catch2/catch.hpp>

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <thread>

namespace {

/// A node that is idle, mixed or allocated; one that is completing the last test's tasks
/// ("comp") comes back within seconds, so that state is waited for (up to a minute), not
/// taken for no Slurm: three tests in a row failed so right after the calibration's arrays.
bool slurm_is_up() {
    for (int wait_s = 0; wait_s < 60; ++wait_s) {
        const auto r = vsl::service::run_command({"sinfo", "--noheader", "--format=%t"});
        if (r.status != 0) return false;
        for (const char* s : {"idle", "mix", "alloc"})
            if (r.out.find(s) != std::string::npos) return true;
        if (r.out.find("comp") == std::string::npos) return false;
        std::this_thread::sleep_for(std::chrono::seconds(1));
    }
    return false;
}

} // namespace

int main(int argc, char** argv) {
    bool listing = false;
    for (int i = 1; i < argc; ++i)
        listing = listing || std::string(argv[i]).rfind("--list", 0) == 0;
    if (!listing && !slurm_is_up()) {
        const char* required = std::getenv("VSL_REQUIRE_SLURM");
        const bool must = required && std::string(required) == "1";
        std::fprintf(stderr,
                     "no Slurm is up here (sinfo shows no usable node): %s; "
                     "scripts/slurm_local.sh starts one\n",
                     must ? "FAILED (VSL_REQUIRE_SLURM=1)" : "skipped");
        return must ? 1 : 77;
    }
    return Catch::Session().run(argc, argv);
}
