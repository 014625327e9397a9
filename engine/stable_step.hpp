#pragma once
// The largest fixed step at which a scene stays bounded under its loading, by bisection: what
// the critical step estimate (critical_step.hpp) and the default dt_safety are measured against.
#include "engine/scene.hpp"

#include <cstdint>
#include <vector>

namespace vsl {

/// What "bounded" means for one trial: the energy balance (work in = stored + dissipated)
/// closes within energy_tolerance of the work, and the mean stress never rises above
/// 1 + stress_tolerance times the highest of the reference run (the same loading at the lowest
/// step tried), sampled every 500 steps. An unstable step shows first in the balance (errors of
/// 0.03 to 50 one bisection step above the last bounded one, 1e-4 below); the stress catches a
/// blow-up. Its highest value, not its value at the end, is compared: a frictionless sample's
/// path is chaotic (it collapses and jams again: mean stresses at the end from 26 Pa to 350 kPa
/// between steps whose balance closed within 1e-4), and a collapse is not an instability.
/// Every trial runs the same time of loading, `steps` steps of the largest step of the bracket.
struct BoundedCriterion {
    std::int64_t steps = 20000;
    double energy_tolerance = 0.02;
    double stress_tolerance = 0.25;
    std::int64_t estimate_every = 1000;
};

struct StepTrial {
    double dt = 0;
    bool bounded = false;
    double energy_error = 0; ///< |balance error| / boundary work
    double mean_stress = 0;  ///< Pa, at the end
    double peak_stress = 0;  ///< Pa, the highest mean stress sampled along the run
    /// With track_estimate, the smallest critical_time_step() of the network along the run
    /// (estimated every estimate_every steps): what a run at the default step would have taken
    /// at its lowest; else the estimate at the start.
    double min_estimate = 0;
};

/// Runs a copy of the scene (its controller and law as set) at a fixed dt for a time;
/// track_estimate: also estimate the critical step along the run (min_estimate), which only the
/// reference run of a bisection needs.
StepTrial run_fixed_step(const Scene& scene, double dt, double duration, const BoundedCriterion& c,
                         double reference_peak, bool track_estimate = false);

struct StepBisection {
    double bounded_dt = 0;   ///< the largest step found bounded
    double unbounded_dt = 0; ///< the smallest found unbounded (0: none up to the bracket's top)
    StepTrial reference;
    int trials = 0;
    std::vector<StepTrial> history; ///< every trial in the order run, the reference first
};

/// The loading of the trials: axial (z) compression at a strain rate, the lateral stresses held
/// at the current mean stress by the controller (a drained triaxial path).
void set_drained_probe(Scene& s, double axial_rate);

/// Bisects in [low, high] (low must be bounded; its run is the reference) until the bracket is
/// narrower than rel_width of it.
StepBisection bisect_stable_step(const Scene& scene, double low, double high,
                                 const BoundedCriterion& c, double rel_width = 0.03);

} // namespace vsl
