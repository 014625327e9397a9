#pragma once
// How a test that makes its own sample shares its progress bar between the generation and the
// loading: by their expected steps, so that the bar rises with the work done rather than
// sitting at a fixed share through a generation that may be nine tenths of the job.
#include "jobs/spec.hpp"

#include <optional>

namespace vsl::jobs {

/// The strain a test's loading runs through at its reference rate, at most: its steps scale
/// with it at a given inertial number. std::nullopt where the spec does not bound the loading
/// in strain (circular, program, a cyclic test at a given q rate).
std::optional<double> strain_budget(const TestSpec& t);

/// The test's expected steps per step of the generation it makes its sample with, from each
/// one's strain and inertial number: at a given inertial number a step strains the sample by
/// I sqrt(p0 / rho) dt / d, which density scaling leaves unchanged (dt grows as sqrt(rho)).
/// `n_start` is the cloud's porosity once made (the spec's until then). std::nullopt when a
/// rate is given as a strain rate or the test's strain is not bounded.
std::optional<double> test_steps_per_generation_step(const TestSpec& t, double n_start);

/// The fraction done of a test that made its own sample, `generation_steps` (the scene's steps
/// when the sample was in place) and `test_steps` since then, at the loading path's progress:
/// the expected total is the prior's (test_steps_per_generation_step, or `fallback_share` for
/// the generation when there is none) until the path has gone 2 %, then moves over to what
/// its own steps per progress say by 10 %.
double embedded_test_fraction(double generation_steps, double test_steps, double progress,
                              std::optional<double> steps_ratio, double fallback_share);

} // namespace vsl::jobs
