#pragma once
// Runs one job to completion: sample generation (section 4.1) or an element test (sections
// 4.3, 5, 6), chunk by chunk, reporting progress, honouring cancel, checkpointing, and watching
// the engine for divergence. The element tests are data for the engine's cell controller.
#include "jobs/job_types.hpp"
#include "jobs/spec.hpp"

namespace vsl::jobs {

/// Runs the job; resume_from is a checkpoint previously given to hooks.checkpoint.
/// Throws JobError (with the reason) or Cancelled.
JobOutput run_job(const JobSpec& spec, const JobHooks& hooks,
                  const std::string* resume_from = nullptr);

} // namespace vsl::jobs
