#include "jobs/runner.hpp"

#include "engine/measure.hpp"
#include "jobs/element_test.hpp"
#include "jobs/generation.hpp"
#include "jobs/job_context.hpp"
#include "jobs/pacer.hpp"
#include "jobs/progress_share.hpp"

#include <chrono>
#include <cmath>
#include <cstdio>
#include <optional>

namespace vsl::jobs {

bool contacts_too_soft(const DeepestContact& d) {
    return d.mean_overlap_ratio > overlap_limit / 5 || d.overlap_ratio > 2 * overlap_limit;
}

namespace {

constexpr double energy_tolerance = 0.05; // |energy balance error| / work, once under way
constexpr int energy_window = 20;         // chunks between energy-growth checks
/// Kinetic over elastic energy below which a deep overlap is the stress's, not a blow-up's (a
/// drained test at the default inertial number runs at about 1e-4).
constexpr double quasi_static_kinetic = 0.01;

/// An energy for a message, to three digits whatever its scale (a small sample's are uJ).
std::string joules(double e) {
    char text[32];
    std::snprintf(text, sizeof text, "%.3g J", e);
    return text;
}

/// The engine either runs right or the job stops with the cause and the remedy.
void watchdog(const Scene& s) {
    const Mat3 sig = s.stress();
    if (!sig.allFinite())
        throw JobError("diverged: the stress is not finite (NaN/inf); the time step is above the "
                       "critical one: reduce numerics.dt_safety");
    if (s.sums().max_overlap_ratio > overlap_limit && s.contact_params().adhesion())
        throw JobError("diverged: a contact overlap reached " +
                       std::to_string(s.sums().max_overlap_ratio) + " of R_mean (limit " +
                       std::to_string(overlap_limit) + ") under adhesion sigma_A = " +
                       std::to_string(s.contact_params().sigma_adhesion / 1e3) +
                       " kPa: the adhesive forces (Eq. 10) are too strong for these contacts: "
                       "reduce adhesion_kPa or raise Ec");
    if (s.sums().max_overlap_ratio > overlap_limit) {
        // A blow-up moves the spheres; a network at rest that carries a contact this deep is
        // the stress's doing, and a slower loading would not help: stop only when the whole
        // network is too soft (contacts_too_soft), and say which it is.
        const double kinetic = kinetic_energy(s), elastic = elastic_energy(s);
        if (!(kinetic < quasi_static_kinetic * elastic))
            throw JobError("diverged: a contact overlap reached " +
                           std::to_string(s.sums().max_overlap_ratio) + " of R_mean (limit " +
                           std::to_string(overlap_limit) +
                           " in motion); the loading is too fast or the contacts too soft for "
                           "this pressure: reduce numerics.inertial_number / strain_rate, or "
                           "raise Ec");
        const DeepestContact d = deepest_contact(s, overlap_limit);
        if (!contacts_too_soft(d)) return;
        char text[640];
        std::snprintf(text, sizeof text,
                      "a contact overlap reached %.3f of R_mean (limit %.2f, Eq. 6) in a "
                      "quasi-static state (kinetic energy %.2g of the elastic): a sphere of "
                      "radius %.3g mm against one of %.3g mm carries %.3g N, %.1f times the "
                      "mean normal force (%zu of %zu contacts past the limit, mean overlap "
                      "%.3g R_mean), at a mean stress of %.0f kPa: the contacts too soft for "
                      "this pressure (the linear spring of Eqs. 1, 9 past its range), which a "
                      "slower loading would not change: raise contact.Ec_MPa, or lower the stress",
                      d.overlap_ratio, overlap_limit, kinetic / elastic, d.r_small * 1e3,
                      d.r_large * 1e3, d.normal_force,
                      d.normal_force / std::max(d.mean_normal_force, 1e-300), d.beyond, d.touching,
                      d.mean_overlap_ratio, s.stress().trace() / 3 / 1e3);
        throw JobError(text);
    }
}

/// Divergence by energy: kinetic energy growing faster than the boundary and the contacts'
/// springs feed it, or a budget that no longer balances, means the integration is creating
/// energy.
void energy_watch(JobContext& c) {
    Scene& s = c.scene();
    if (!s.track_energy()) return;
    EnergyWatchVars& e = c.vars().energy;
    const std::int64_t chunks = (e.chunks += 1);
    if (chunks % energy_window != 0) return;
    const EnergyBudget b = energy_budget(s);
    if (!std::isfinite(b.kinetic) || !std::isfinite(b.elastic))
        throw JobError("diverged: the energy is not finite; the time step is above the "
                       "critical one: reduce numerics.dt_safety (or alpha_r)");
    const double grown = b.kinetic - e.kinetic_ref;
    const double fed = b.boundary_work - e.work_ref;
    // A sample that liquefies or collapses turns the elastic energy of its contacts into
    // motion while the boundary takes work out: that release feeds the motion too.
    const double released = e.elastic_ref.value_or(b.elastic) - b.elastic;
    if (grown > 10 * std::max(fed + released, 0.0) && b.kinetic > 10 * e.kinetic_ref &&
        b.kinetic > b.elastic && b.kinetic > 0)
        throw JobError("diverged: kinetic energy grew by " + joules(grown) +
                       " while the boundary supplied " + joules(fed) +
                       " and the contacts released " + joules(released) +
                       "; the integration is unstable: reduce numerics.dt_safety");
    // The balance is checked in quasi-static stages; a compressed cloud (step 1) is a
    // granular gas whose collisions carry O(dt) energy errors of either sign.
    if (c.st.phase != gen_compression && chunks >= 10 * energy_window &&
        std::abs(b.relative_error) > energy_tolerance)
        throw JobError("energy balance broken: error " + std::to_string(b.relative_error) +
                       " of the work (work " + std::to_string(b.boundary_work) + " J, stored " +
                       std::to_string(b.elastic_change + b.kinetic_change) + " J, dissipated " +
                       std::to_string(b.dissipated) + " J; tolerance " +
                       std::to_string(energy_tolerance) +
                       "); the time step is too large for this stiffness: reduce "
                       "numerics.dt_safety");
    e.kinetic_ref = b.kinetic;
    e.work_ref = b.boundary_work;
    e.elastic_ref = b.elastic;
}

class Runner {
  public:
    Runner(const JobSpec& spec, const JobHooks& hooks, JobState state)
        : c_{spec, hooks, std::move(state)} {
        if (spec.test) test_.emplace(c_); // the loading path, chosen once
    }
    Runner(const Runner&) = delete;
    Runner& operator=(const Runner&) = delete;

    JobOutput run() {
        const auto start = std::chrono::steady_clock::now();
        const JobHooks& hooks = c_.hooks;
        const Numerics& num =
            c_.spec.generation ? c_.spec.generation->numerics : c_.spec.test->numerics;
        // the hooks decide how often progress and series are written; these only bound the calls
        Pacer progress_calls(std::chrono::milliseconds(20)),
            series_calls(std::chrono::milliseconds(200));
        Pacer checkpoints(std::chrono::duration<double>(num.checkpoint_every_s), false);
        Pacer thread_polls(std::chrono::seconds(2));
        int threads = num.threads;
        while (!finished()) {
            use_threads(thread_polls, num.threads, threads);
            if (hooks.cancelled && hooks.cancelled()) {
                // A stop (service shutdown, Slurm pre-emption or time limit) resumes from here
                // rather than from the last periodic checkpoint; a cancel drops it.
                if (hooks.checkpoint) hooks.checkpoint(save_job_state(c_.st));
                throw Cancelled();
            }
            advance();
            if (c_.st.scene && c_.st.scene->step_count > num.max_steps)
                throw JobError(stage() + ": the job ran numerics.max_steps (" +
                               std::to_string(num.max_steps) +
                               ") steps without finishing; raise the loading rate or max_steps");
            if (c_.st.scene) {
                try {
                    watchdog(c_.scene());
                    energy_watch(c_);
                } catch (const JobError& e) {
                    throw JobError(stage() + ": " + e.what());
                }
            }
            if (hooks.progress && progress_calls.due()) {
                const double elapsed =
                    std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
                Progress p;
                // Never backwards: a cyclic test's p' recovers within a cycle, and its measure
                // (the larger of cycles / max_cycles and 1 - p'/p0) with it.
                reported_ = std::max(reported_, std::clamp(fraction(), 0.0, 1.0));
                p.fraction = reported_;
                p.eta_s = eta(elapsed);
                p.stage = stage();
                hooks.progress(p);
            }
            if (hooks.series && series_calls.due()) hooks.series(c_.st.series);
            if (hooks.checkpoint && checkpoints.due()) hooks.checkpoint(save_job_state(c_.st));
        }
        JobOutput out;
        out.summary = c_.st.summary;
        out.series = c_.st.series;
        if (c_.spec.generation) out.sample = c_.st.sample;
        return out;
    }

    void set_start_fraction() { reported_ = start_fraction_ = fraction(); }

    /// The scene runs on `threads`: the spec's, or more when the executor has idle cores (asked
    /// every poll). A loaded or new scene (a resume, a sample taken over) gets it at once.
    void use_threads(Pacer& polls, int floor, int& threads) {
        if (c_.hooks.threads && polls.due()) threads = std::max(floor, c_.hooks.threads());
        if (c_.st.scene && c_.st.scene->integrator_params().threads != threads)
            c_.st.scene->set_threads(threads);
    }

  private:
    bool finished() const { return c_.st.phase == (c_.is_generation() ? gen_done : test_done); }

    void advance() {
        switch (c_.st.phase) {
        case gen_cloud:
        case gen_compression:
        case gen_adhesion_reduction:
        case gen_consolidation:
            advance_generation(c_);
            // A test's own sample is ready: the test takes it over in the same chunk.
            if (c_.st.phase == gen_done && test_) test_->after_sample_acquired();
            break;
        case test_acquire:
            test_->acquire();
            break;
        case test_consolidate:
            test_->consolidate();
            break;
        case test_setup:
            test_->setup();
            break;
        case test_main:
        case test_second:
            test_->chunk();
            break;
        default:
            throw JobError("internal: unknown phase " + std::to_string(c_.st.phase));
        }
    }

    /// Seconds left at the mean rate since this run started; -1 until that rate means
    /// something: the first seconds of a run (and the first percent of its progress) are its
    /// setup and first contacts, whose rate said 42 min one second and 8 s the next.
    double eta(double elapsed) const {
        const double done_here = reported_ - start_fraction_;
        if (elapsed < eta_settle_s || done_here < eta_settle_fraction) return -1;
        return elapsed / done_here * (1 - reported_);
    }

    double fraction() const {
        const JobState& st = c_.st;
        const double g = generation_progress(c_);
        if (c_.is_generation()) return st.phase == gen_done ? 1.0 : g;
        if (st.phase == test_done) return 1.0;
        const TestSpec& t = c_.test();
        const double progress = std::clamp(st.vars.test.progress, 0.0, 1.0);
        if (t.sample.source != SampleSource::generate && t.sample.source != SampleSource::packing)
            return progress; // a stored sample: the loading alone
        // A sample made here: the generation's share of the steps, expected before the test
        // runs (an imported packing's consolidation: a fixed share), then measured.
        constexpr double fallback_share = 0.3;
        const auto ratio =
            t.sample.source == SampleSource::generate
                ? test_steps_per_generation_step(t, st.vars.generation.n_start > 0
                                                        ? st.vars.generation.n_start
                                                        : t.sample.generate.cloud_porosity)
                : std::nullopt;
        if (st.phase < test_acquire) return g * (ratio ? 1 / (1 + *ratio) : fallback_share);
        // nothing done yet: an embedded sample's generation comes next and starts at 0 (the
        // reported progress never goes back, so a share here would stand all through it)
        if (st.phase == test_acquire) return 0.0;
        const double made = double(st.vars.test.step0);
        const double own = st.scene ? double(st.scene->step_count) - made : 0.0;
        return embedded_test_fraction(made, own, progress, ratio, fallback_share);
    }

    std::string stage() const {
        switch (c_.st.phase) {
        case gen_cloud:
            return "cloud";
        case gen_compression:
            return "generation step 1: compression to n_t";
        case gen_adhesion_reduction:
            return "generation step 2: adhesion reduction";
        case gen_consolidation:
            return "generation step 3: consolidation to p0";
        case test_acquire:
            return "loading sample";
        case test_consolidate:
            return "consolidation to p0";
        case test_setup:
            return "setup";
        case test_main:
        case test_second:
            if (c_.test().kind == TestKind::cyclic_undrained)
                return "cyclic undrained: cycle " +
                       std::to_string(c_.st.vars.cyclic.half_cycles / 2 + 1) + " of " +
                       std::to_string(c_.test().max_cycles);
            if (c_.test().kind == TestKind::program) {
                const auto& stages = c_.test().program.stages;
                const auto k =
                    std::min<std::size_t>(std::size_t(c_.st.vars.program.stage), stages.size() - 1);
                return "program: stage " + std::to_string(k + 1) + " of " +
                       std::to_string(stages.size()) + " (" + stages[k].name + ")";
            }
            return to_string(c_.test().kind);
        default:
            return "done";
        }
    }

    JobContext c_;
    std::optional<ElementTest> test_;
    double start_fraction_ = 0;
    double reported_ = 0; ///< the largest fraction reported so far
    static constexpr double eta_settle_s = 5, eta_settle_fraction = 0.02;
};

} // namespace

JobOutput run_job(const JobSpec& spec, const JobHooks& hooks, const std::string* resume_from) {
    if (!spec.generation && !spec.test) throw JobError("spec has no job kind");
    JobState st;
    if (resume_from) {
        st = load_job_state(*resume_from);
    } else {
        st.phase = spec.generation ? gen_cloud : test_acquire;
    }
    Runner r(spec, hooks, std::move(st));
    r.set_start_fraction();
    return r.run();
}

} // namespace vsl::jobs
