#pragma once
// Runs one job to completion: sample generation (section 4.1) or an element test (sections
// 4.3, 5, 6), chunk by chunk, reporting progress, honouring cancel, checkpointing, and watching
// the engine for divergence. The element tests are data for the engine's cell controller.
#include "engine/measure.hpp"
#include "jobs/job_types.hpp"
#include "jobs/spec.hpp"

namespace vsl::jobs {

/// The deepest overlap a contact may reach, as a fraction of R_mean (Eq. 6), before the watchdog
/// looks at the network; past it while the spheres move, the job has diverged.
constexpr double overlap_limit = 0.25;

/// Whether a network at rest whose deepest contact is past overlap_limit has contacts too soft
/// for its stress: its mean overlap past a fifth of the limit (the whole network deep, as under
/// 20 MPa with Table 1's Ec: 0.089 R_mean), or one contact past twice the limit (a sphere half
/// inside another). One deep contact among thousands that are not (a small sphere carrying six
/// times the mean force, 0.252 R_mean, mean 0.012, in one draw of the paper's drained test at
/// 500 kPa) is the grading's extreme, not a soft law: the job goes on.
bool contacts_too_soft(const DeepestContact& d);

/// Runs the job; resume_from is a checkpoint previously given to hooks.checkpoint.
/// Throws JobError (with the reason) or Cancelled.
JobOutput run_job(const JobSpec& spec, const JobHooks& hooks,
                  const std::string* resume_from = nullptr);

} // namespace vsl::jobs
