#pragma once
// What the parts of a running job share: its spec, hooks and state, the phases it goes through,
// and the helpers that generation (section 4.1) and the element tests both use.
#include "jobs/job_state.hpp"
#include "jobs/spec.hpp"

#include <string>

namespace vsl::jobs {

// Phases, saved in checkpoints by number: the numbers never change. Generation (section 4.1)
// first, then the element test.
enum Phase : int {
    gen_cloud = 0,
    gen_compression = 1,        // step 1: strain-controlled isotropic compression, mu = 0,
                                // adhesion sigma_A on, to the target porosity n_t
    gen_adhesion_reduction = 2, // step 2: adhesion reduced at fixed volume until 0 or p = p0
    gen_consolidation = 3,      // step 3: adhesion off, nominal friction, stress-controlled
                                // isotropic compression to p0 at equilibrium
    gen_done = 4,
    test_acquire = 10,
    test_consolidate = 11,
    test_setup = 12,
    test_main = 13,   // the loading path proper
    test_second = 14, // second stage where a path has one (q-constant, circular)
    test_done = 99,
};

constexpr double kPa = 1e3;

double mean_diameter(const Scene& s);
/// The integrator of the numerics; rotational_inertia_scale 0 (derived) is 1 here.
IntegratorParams integrator_from(const Numerics& n);
/// The spins' inertial number sqrt(s) I that a derived rotational_inertia_scale s stays within:
/// the loading rate that the accuracy study finds below the seed scatter (docs/accuracy.md).
constexpr double spin_inertial_number_max = 0.01;
/// Gives a test's scene (tested at p0) its integrator, and its servo a per-step gain for it.
///
/// A derived rotational_inertia_scale (0, the default) is, in a drained test,
/// rotational_inertia_balance() of the network the test starts from, at most
/// (spin_inertial_number_max / I)^2 for the loading's inertial number I, and fixed for the rest
/// of the test (checkpoints carry it): a quasi-static test's answer does not feel the rolling
/// spring's fast spin modes, which would otherwise set the step (docs/time_step.md). In a test
/// that can collapse (undrained, q-constant, cyclic) it is 1: a collapse is dynamic, and with
/// the spins 16 times heavier the q-constant test's collapse took twice the records. The servo
/// removes a fraction of the stress error per step (CellController::gain); that fraction grows with
/// the linear limit over the unscaled one, so that the servo keeps its time constant in seconds
/// when the steps lengthen. Returns the factor.
double set_test_integrator(Scene& s, const Numerics& n, double p0, const TestSpec& test);
/// Strain rate of the loading: given, or from the inertial number at pressure p.
double reference_rate(const Numerics& n, const Scene& s, double p);
/// True when every principal stress is within tol * p0 of p0.
bool controlled_stress_reached(const Scene& s, double p0, double tol);

/// The job being run: spec, hooks and the state a checkpoint saves.
struct JobContext {
    const JobSpec& spec;
    const JobHooks& hooks;
    JobState st;

    Scene& scene() { return *st.scene; }
    ProtocolVars& vars() { return st.vars; }
    bool is_generation() const { return spec.generation.has_value(); }
    const TestSpec& test() const { return *spec.test; }
    /// The generation of this job: the job itself, or the one that makes the test's sample.
    const GenerationSpec& generation() const {
        return spec.generation ? *spec.generation : spec.test->sample.generate;
    }
    /// The numerics of the current phase.
    const Numerics& num() const;

    /// Starts the energy budget of a stage (masses or the reference state just changed).
    void start_budget();
    /// Stores the energy budget under `key` of the summary when energy is tracked.
    void store_energy_summary(const char* key);
    /// Isotropic stress control at p0, strain rates bounded by rate.
    void start_isotropic_servo(double p0, double rate);
    /// One chunk of stress-controlled consolidation; true once at equilibrium (4.1, step 3).
    bool consolidation_chunk(double p0, const Equilibrium& eq, long long step_budget,
                             const char* what);
};

} // namespace vsl::jobs
