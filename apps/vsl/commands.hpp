#pragma once
// The commands of `vsl`, one group a file: jobs (validate, run, show), processes (worker, task),
// the service (serve and its wiring; demo), campaigns and studies, regress. cli.cpp parses the
// arguments and calls them; each returns the exit status.
#include "apps/vsl/args.hpp"

#include <string>

namespace vsl::cli {

int cmd_validate(const Args& a);
int cmd_run(const Args& a);
int cmd_show(const Args& a);

int cmd_worker(const Args& a);
/// `vsl task DIR`: exit 0 with a result, 1 when the job failed (failure.json says why), 75
/// (EX_TEMPFAIL) when stopped by a signal without a verdict: the next task resumes.
int cmd_task(const Args& a);

int cmd_serve(const Args& a);
int cmd_demo(const Args& a);
/// The small drained test of `vsl demo` (about 3 s on one core).
std::string demo_spec_json();

/// `vsl campaign FILE`: a campaign run here; its table, and a liquefaction curve's regression.
int cmd_campaign(const Args& a);
/// `vsl study stability|accuracy`.
int cmd_study(const Args& a);
/// `vsl study accuracy`: the error of cheaper settings against the costliest, and the seed
/// scatter it is read against; stored as a campaign in --db, like any other.
int cmd_study_accuracy(const Args& a);
int cmd_study_protocol(const Args& a);

/// `vsl regress SUITE_DIR ...`: the suite runs in this process; regress/regress.hpp does the work.
int cmd_regress(const Args& a);

} // namespace vsl::cli
