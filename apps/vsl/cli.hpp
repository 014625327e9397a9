#pragma once
// The `vsl` command line: run, show, validate, campaign, study, regress, serve, demo, worker,
// task. apps/vsl/main.cpp only calls cli_main; commands.hpp lists the commands.

namespace vsl::cli {

/// Exit codes: 0 ok, 1 a job or the service failed, 2 bad usage or an invalid spec,
/// 130 cancelled with Ctrl-C.
int cli_main(int argc, char** argv);

} // namespace vsl::cli
