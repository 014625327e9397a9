#pragma once
// The `vsl` command line: run, show, validate, study, regress, serve, demo, worker.
// apps/vsl_main.cpp only calls cli_main.
#include <string>

namespace vsl::service {

/// Exit codes: 0 ok, 1 a job or the service failed, 2 bad usage or an invalid spec,
/// 130 cancelled with Ctrl-C.
int cli_main(int argc, char** argv);

/// The small drained test of `vsl demo` (about 3 s on one core).
std::string demo_spec_json();

} // namespace vsl::service
