#pragma once
// Sample generation, the three-step method of section 4.1: from a cloud of non-overlapping
// spheres, (1) strain-controlled isotropic compression with mu = 0 and an adhesion sigma_A to
// the target porosity n_t, (2) reduction of the adhesion at fixed volume until sigma_A = 0 or
// p = p0, (3) adhesion off, nominal friction, stress-controlled isotropic compression to p0 at
// equilibrium. n_t sets the density and sigma_A the connectivity, independently.
#include "jobs/job_context.hpp"

namespace vsl::jobs {

/// One chunk of the generation in phase gen_cloud .. gen_consolidation; ends in gen_done with
/// the sample in st.sample.
void advance_generation(JobContext& c);

/// Adds the generation series (a row per 1000 steps and one at the end of each step).
void add_generation_series(JobContext& c);
/// Starts step 3 on the scene as it is: also how an imported packing is brought to p0.
void start_consolidation_to_p0(JobContext& c, const GenerationSpec& g);

/// 0..1 through the generation, from the phase and its progress.
double generation_progress(const JobContext& c);

/// 0..1 toward step 3's equilibrium: the worst axis's |sigma - p0| / p0 and the unbalanced
/// force ratio, each on a log scale from 1 to its tolerance in `eq`; the laggard of the two.
double equilibrium_progress(double stress_off, double unbalanced, const Equilibrium& eq);

} // namespace vsl::jobs
