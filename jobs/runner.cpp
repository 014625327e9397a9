#include "jobs/runner.hpp"

#include "engine/checkpoint.hpp"
#include "engine/cloud.hpp"
#include "engine/measure.hpp"
#include "engine/spatial_order.hpp"
#include "jobs/job_state.hpp"
#include "jobs/pacer.hpp"
#include "jobs/state_point.hpp"

#include <chrono>
#include <cmath>
#include <cstdio>

namespace vsl::jobs {

namespace {

// Phases. Generation (section 4.1) first, then the element test.
enum Phase : int {
    gen_cloud = 0,
    gen_step1 = 1, // strain-controlled isotropic compression, mu = 0, adhesion on, to n_t
    gen_step2 = 2, // adhesion reduced at fixed volume until 0 or p = p0
    gen_step3 = 3, // adhesion off, nominal friction, stress-controlled to p0 at equilibrium
    gen_done = 4,
    test_acquire = 10,
    test_consolidate = 11,
    test_setup = 12,
    test_main = 13,   // the loading path proper
    test_second = 14, // second stage where a path has one (q-constant, circular)
    test_done = 99,
};

constexpr int chunk_steps = 50;
constexpr double kPa = 1e3;
constexpr double overlap_limit = 0.25;    // fraction of R_mean (Eq. 6), the length kn scales with
constexpr double energy_tolerance = 0.05; // |energy balance error| / work, once under way
constexpr int energy_window = 20;         // chunks between energy-growth checks

/// An energy for a message, to three digits whatever its scale (a small sample's are uJ).
std::string joules(double e) {
    char text[32];
    std::snprintf(text, sizeof text, "%.3g J", e);
    return text;
}

double mean_diameter(const Scene& s) {
    double d = 0;
    for (double r : s.particles.radius) d += 2 * r;
    return d / static_cast<double>(s.particles.size());
}

IntegratorParams integrator_from(const Numerics& n) {
    IntegratorParams ip;
    ip.damping = n.damping;
    ip.dt_safety = n.dt_safety;
    ip.density_scale = n.density_scale;
    ip.skin_factor = n.skin_factor;
    ip.threads = n.threads;
    return ip;
}

/// Strain rate of the loading: given, or from the inertial number at pressure p.
double reference_rate(const Numerics& n, const Scene& s, double p) {
    if (n.strain_rate > 0) return n.strain_rate;
    const double rho = s.integrator_params().density * s.integrator_params().density_scale;
    return n.inertial_number * std::sqrt(p / rho) / mean_diameter(s);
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
    if (s.sums().max_overlap_ratio > overlap_limit)
        throw JobError("diverged: a contact overlap reached " +
                       std::to_string(s.sums().max_overlap_ratio) + " of R_mean (limit " +
                       std::to_string(overlap_limit) +
                       "); the loading is too fast or the contacts too soft for this pressure: "
                       "reduce numerics.inertial_number / strain_rate, or raise Ec");
}

bool controlled_stress_reached(const Scene& s, double p0, double tol) {
    const Vec3 d = s.stress().diagonal();
    for (int a = 0; a < 3; ++a)
        if (std::abs(d[a] - p0) > tol * p0) return false;
    return true;
}

class Runner {
  public:
    Runner(const JobSpec& spec, const JobHooks& hooks, JobState state)
        : spec_(spec), hooks_(hooks), st_(std::move(state)) {}

    JobOutput run() {
        const auto start = std::chrono::steady_clock::now();
        const Numerics& num = spec_.generation ? spec_.generation->numerics : spec_.test->numerics;
        // the hooks decide how often progress and series are written; these only bound the calls
        Pacer progress_calls(std::chrono::milliseconds(20)),
            series_calls(std::chrono::milliseconds(200));
        Pacer checkpoints(std::chrono::duration<double>(num.checkpoint_every_s), false);
        while (!finished()) {
            if (hooks_.cancelled && hooks_.cancelled()) {
                // A stop (service shutdown, Slurm pre-emption or time limit) resumes from here
                // rather than from the last periodic checkpoint; a cancel drops it.
                if (hooks_.checkpoint) hooks_.checkpoint(save_job_state(st_));
                throw Cancelled();
            }
            advance();
            if (st_.scene) {
                try {
                    watchdog(*st_.scene);
                    energy_watch();
                } catch (const JobError& e) {
                    throw JobError(stage() + ": " + e.what());
                }
            }
            if (hooks_.progress && progress_calls.due()) {
                const double elapsed =
                    std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
                Progress p;
                p.fraction = std::clamp(fraction(), 0.0, 1.0);
                const double done_here = p.fraction - start_fraction_;
                p.eta_s = done_here > 1e-3 ? elapsed / done_here * (1 - p.fraction) : -1;
                p.stage = stage();
                hooks_.progress(p);
            }
            if (hooks_.series && series_calls.due()) hooks_.series(st_.series);
            if (hooks_.checkpoint && checkpoints.due()) hooks_.checkpoint(save_job_state(st_));
        }
        JobOutput out;
        out.summary = st_.summary;
        out.series = st_.series;
        if (spec_.generation) out.sample = st_.sample;
        return out;
    }

    void set_start_fraction() { start_fraction_ = fraction(); }

  private:
    bool finished() const {
        return spec_.generation ? st_.phase == gen_done : st_.phase == test_done;
    }
    Scene& scene() { return *st_.scene; }

    /// Starts the energy budget of a stage (masses or the reference state just changed).
    void start_budget() {
        scene().set_track_energy(num().track_energy);
        if (!num().track_energy) return;
        start_energy_budget(scene());
        st_.v["energy_chunks"] = 0;
        st_.v["ke_ref"] = kinetic_energy(scene());
        st_.v["work_ref"] = 0;
        st_.v["elastic_ref"] = energy_budget(scene()).elastic;
    }

    const Numerics& num() const {
        return spec_.generation ? spec_.generation->numerics
                                : (st_.phase < test_acquire ? spec_.test->sample.generate.numerics
                                                            : spec_.test->numerics);
    }

    /// Divergence by energy: kinetic energy growing faster than the boundary and the contacts'
    /// springs feed it, or a budget that no longer balances, means the integration is creating
    /// energy.
    void energy_watch() {
        Scene& s = scene();
        if (!s.track_energy()) return;
        const double chunks = (st_.v["energy_chunks"] += 1);
        if (std::fmod(chunks, energy_window) != 0) return;
        const EnergyBudget b = energy_budget(s);
        if (!std::isfinite(b.kinetic) || !std::isfinite(b.elastic))
            throw JobError("diverged: the energy is not finite; the time step is above the "
                           "critical one: reduce numerics.dt_safety (or alpha_r)");
        const double grown = b.kinetic - st_.v["ke_ref"];
        const double fed = b.boundary_work - st_.v["work_ref"];
        // A sample that liquefies or collapses turns the elastic energy of its contacts into
        // motion while the boundary takes work out: that release feeds the motion too.
        const double released = st_.get("elastic_ref", b.elastic) - b.elastic;
        if (grown > 10 * std::max(fed + released, 0.0) && b.kinetic > 10 * st_.v["ke_ref"] &&
            b.kinetic > b.elastic && b.kinetic > 0)
            throw JobError("diverged: kinetic energy grew by " + joules(grown) +
                           " while the boundary supplied " + joules(fed) +
                           " and the contacts released " + joules(released) +
                           "; the integration is unstable: reduce numerics.dt_safety");
        // The balance is checked in quasi-static stages; a compressed cloud (step 1) is a
        // granular gas whose collisions carry O(dt) energy errors of either sign.
        if (st_.phase != gen_step1 && chunks >= 10 * energy_window &&
            std::abs(b.relative_error) > energy_tolerance)
            throw JobError("energy balance broken: error " + std::to_string(b.relative_error) +
                           " of the work (work " + std::to_string(b.boundary_work) + " J, stored " +
                           std::to_string(b.elastic_change + b.kinetic_change) + " J, dissipated " +
                           std::to_string(b.dissipated) + " J; tolerance " +
                           std::to_string(energy_tolerance) +
                           "); the time step is too large for this stiffness: reduce "
                           "numerics.dt_safety");
        st_.v["ke_ref"] = b.kinetic;
        st_.v["work_ref"] = b.boundary_work;
        st_.v["elastic_ref"] = b.elastic;
    }

    void store_energy_summary(const char* key) {
        if (!scene().track_energy()) return;
        const EnergyBudget b = energy_budget(scene());
        st_.summary[key] = {{"boundary_work_J", b.boundary_work},
                            {"elastic_change_J", b.elastic_change},
                            {"kinetic_change_J", b.kinetic_change},
                            {"dissipated_J", b.dissipated},
                            {"relative_error", b.relative_error}};
    }

    void advance() {
        switch (st_.phase) {
        case gen_cloud:
            make_cloud(generation());
            break;
        case gen_step1:
            step1(generation());
            break;
        case gen_step2:
            step2(generation());
            break;
        case gen_step3:
            step3(generation());
            break;
        case test_acquire:
            acquire();
            break;
        case test_consolidate:
            consolidate();
            break;
        case test_setup:
            setup_test();
            break;
        case test_main:
        case test_second:
            run_test_chunk();
            break;
        default:
            throw JobError("internal: unknown phase " + std::to_string(st_.phase));
        }
    }

    const GenerationSpec& generation() const {
        return spec_.generation ? *spec_.generation : spec_.test->sample.generate;
    }

    // ---------------------------------------------------------------- generation (4.1)

    void add_generation_series() {
        st_.series.emplace_back("generation",
                                std::vector<std::string>{"step", "time", "n", "p_kPa", "z", "zm",
                                                         "sigma_A_kPa", "unbalanced"});
    }

    void make_cloud(const GenerationSpec& g) {
        Rng rng(g.seed);
        const SizeDistribution psd =
            g.psd.empty() ? SizeDistribution::hostun_rf() : SizeDistribution(g.psd);
        Packing p;
        try {
            p = random_cloud(static_cast<std::size_t>(g.spheres), psd, g.cloud_porosity, rng);
        } catch (const std::invalid_argument& e) {
            throw JobError(std::string("generation: ") + e.what());
        }
        Cell cell;
        cell.h = p.h;
        cell.h_ref = p.h;
        ContactParams cp = g.contact;
        cp.use_constant_mu = true; // step 1: mu = 0
        cp.constant_mu = 0.0;
        cp.sigma_adhesion = g.adhesion;
        try {
            st_.scene = std::make_unique<Scene>(cell, p.positions, p.radii, cp,
                                                integrator_from(g.numerics));
        } catch (const std::invalid_argument& e) {
            throw JobError(std::string("generation: ") + e.what());
        }
        scene().rng = rng;
        start_budget();
        const double rate = reference_rate(g.numerics, scene(), g.p0);
        st_.v["rate"] = rate;
        st_.v["n_start"] = porosity(scene());
        scene().controller.enabled = true;
        for (auto& a : scene().controller.axes) a = AxisControl::rate(rate);
        add_generation_series();
        st_.phase = gen_step1;
    }

    void record_generation(int step) {
        const Scene& s = scene();
        const Connectivity c = connectivity(s);
        st_.table("generation")
            .add({double(step), s.time, porosity(s), mean_stress(s) / kPa, c.z, c.z_m,
                  s.contact_params().sigma_adhesion / kPa, unbalanced_force_ratio(s)});
    }

    void maybe_record_generation(int step) {
        if (scene().step_count % (chunk_steps * 20) == 0) record_generation(step);
    }

    void step1(const GenerationSpec& g) {
        scene().run(chunk_steps);
        maybe_record_generation(1);
        const double n = porosity(scene());
        if (mean_stress(scene()) > 1000 * g.p0)
            throw JobError("generation step 1: the mean stress exceeds 1000 p0 before reaching "
                           "target_porosity (n = " +
                           std::to_string(n) +
                           "); target_porosity is below what this PSD can reach: raise it");
        if (scene().step_count > g.equilibrium.max_steps)
            throw JobError("generation step 1 did not reach target_porosity within "
                           "equilibrium.max_steps");
        if (n <= g.target_porosity) {
            record_generation(1);
            st_.summary["step1"] = {{"n", n},
                                    {"p_kPa", mean_stress(scene()) / kPa},
                                    {"z", connectivity(scene()).z},
                                    {"steps", scene().step_count}};
            // Step 2: fixed volume, adhesion decreasing linearly over the time needed to strain
            // the sample by 2 % at the reference rate.
            for (auto& a : scene().controller.axes) a = AxisControl::rate(0.0);
            st_.v["t2_start"] = scene().time;
            st_.v["t2_duration"] = 0.02 / st_.v["rate"];
            start_budget();
            st_.phase = g.adhesion > 0 && mean_stress(scene()) > g.p0 ? gen_step2 : gen_step3;
            if (st_.phase == gen_step3) start_step3(g);
        }
    }

    void step2(const GenerationSpec& g) {
        const double f = (scene().time - st_.v["t2_start"]) / st_.v["t2_duration"];
        ContactParams cp = scene().contact_params();
        cp.sigma_adhesion = std::max(0.0, g.adhesion * (1 - f));
        scene().set_contact_params(cp);
        scene().run(chunk_steps);
        maybe_record_generation(2);
        if (cp.sigma_adhesion == 0 || mean_stress(scene()) <= g.p0) {
            record_generation(2);
            st_.summary["step2"] = {{"sigma_A_end_kPa", cp.sigma_adhesion / kPa},
                                    {"p_kPa", mean_stress(scene()) / kPa},
                                    {"z", connectivity(scene()).z}};
            start_step3(g);
        }
    }

    void start_step3(const GenerationSpec& g) {
        ContactParams cp = g.contact; // nominal friction (Eq. 4 unless constant), no adhesion
        cp.sigma_adhesion = 0;
        scene().set_contact_params(cp);
        start_budget();
        start_isotropic_servo(g.p0, st_.v["rate"]);
        st_.v["p_target"] = g.p0;
        st_.phase = gen_step3;
    }

    void start_isotropic_servo(double p0, double rate) {
        auto& ctl = scene().controller;
        ctl.enabled = true;
        ctl.max_strain_rate = rate;
        for (int a = 0; a < 3; ++a) ctl.axes[a] = AxisControl::stress_on_axis(a, p0);
    }

    /// One chunk of stress-controlled consolidation; true once at equilibrium (4.1, step 3).
    bool consolidation_chunk(double p0, const Equilibrium& eq, long long step_budget,
                             const char* what) {
        scene().run(chunk_steps);
        const bool at_stress = controlled_stress_reached(scene(), p0, eq.stress_tolerance);
        if (at_stress && unbalanced_force_ratio(scene()) < eq.unbalanced) return true;
        if (scene().step_count > step_budget)
            throw JobError(std::string(what) +
                           ": no equilibrium within equilibrium.max_steps (p = " +
                           std::to_string(mean_stress(scene()) / kPa) +
                           " kPa, unbalanced = " + std::to_string(unbalanced_force_ratio(scene())) +
                           "); raise max_steps or relax equilibrium.unbalanced");
        return false;
    }

    void step3(const GenerationSpec& g) {
        if (!st_.v.count("step3_budget"))
            st_.v["step3_budget"] = double(scene().step_count + g.equilibrium.max_steps);
        const bool done =
            consolidation_chunk(st_.v["p_target"], g.equilibrium, (long long)st_.v["step3_budget"],
                                "generation step 3");
        maybe_record_generation(3);
        if (done) {
            record_generation(3);
            st_.v.erase("step3_budget");
            finish_generation(g);
        }
    }

    /// Describes the consolidated sample and stores it (generation jobs) or hands it on.
    SampleOutput describe_sample(const GenerationSpec& g) {
        Scene& s = scene();
        s.controller.enabled = false;
        for (auto& v : s.particles.vel) v.setZero();
        for (auto& w : s.particles.angvel) w.setZero();
        s.cell.vel_grad.setZero();
        const Connectivity c = connectivity(s);
        const double n0 = porosity(s);
        SampleOutput o;
        o.meta = {{"n0", n0},
                  {"e0", n0 / (1 - n0)},
                  {"z0", c.z},
                  {"zm0", c.z_m},
                  {"p0_kPa", g.p0 / kPa},
                  {"p_kPa", mean_stress(s) / kPa},
                  {"unbalanced", unbalanced_force_ratio(s)},
                  {"spheres", g.spheres},
                  {"seed", g.seed},
                  {"target_porosity", g.target_porosity},
                  {"adhesion_kPa", g.adhesion / kPa},
                  {"d_mean_mm", mean_diameter(s) * 1e3},
                  {"steps", s.step_count}};
        o.state = save_checkpoint(s);
        return o;
    }

    void finish_generation(const GenerationSpec& g) {
        store_energy_summary("generation_energy");
        SampleOutput o = describe_sample(g);
        st_.summary["sample"] = o.meta;
        for (auto it = o.meta.begin(); it != o.meta.end(); ++it) st_.summary[it.key()] = it.value();
        st_.sample = std::move(o);
        st_.phase = gen_done;
        if (!spec_.generation) after_sample_acquired();
    }

    // ---------------------------------------------------------------- element tests

    const TestSpec& test() const { return *spec_.test; }

    void acquire() {
        const TestSpec& t = test();
        switch (t.sample.source) {
        case SampleSource::generate:
            st_.phase = gen_cloud;
            return;
        case SampleSource::id:
        case SampleSource::job: {
            const bool by_job = t.sample.source == SampleSource::job;
            const auto& load = by_job ? hooks_.load_job_sample : hooks_.load_sample;
            const std::string field = by_job ? "sample.job" : "sample.id";
            if (!load) throw JobError(field + ": no sample store available");
            SampleOutput o;
            try {
                o = load(t.sample.id);
            } catch (const std::out_of_range&) {
                throw JobError(field + ": no sample " + (by_job ? "made by job " : "with id ") +
                               std::to_string(t.sample.id));
            }
            st_.scene = std::make_unique<Scene>(load_checkpoint(o.state));
            st_.summary["sample"] = o.meta;
            st_.v["sample_p0"] = o.meta.value("p0_kPa", mean_stress(scene()) / kPa) * kPa;
            after_sample_acquired();
            return;
        }
        case SampleSource::packing: {
            Packing p;
            try {
                p = parse_packing(t.sample.packing);
            } catch (const std::invalid_argument& e) {
                throw JobError(std::string("sample.packing: ") + e.what());
            }
            sort_spatially(p);
            Cell cell;
            cell.h = p.h;
            cell.h_ref = p.h;
            const GenerationSpec& g = t.sample.generate;
            try {
                st_.scene = std::make_unique<Scene>(cell, p.positions, p.radii, g.contact,
                                                    integrator_from(g.numerics));
            } catch (const std::invalid_argument& e) {
                throw JobError(std::string("sample.packing: ") + e.what());
            }
            st_.v["rate"] = reference_rate(g.numerics, scene(), g.p0);
            add_generation_series();
            start_step3(g); // imported packings are consolidated to p0 like step 3
            return;
        }
        }
    }

    void after_sample_acquired() {
        if (!st_.v.count("sample_p0")) st_.v["sample_p0"] = generation().p0;
        const TestSpec& t = test();
        Scene& s = scene();
        if (t.contact) s.set_contact_params(*t.contact);
        s.set_integrator_params(integrator_from(t.numerics));
        start_budget();
        const double p0 = t.p0.value_or(st_.v["sample_p0"]);
        st_.v["p0"] = p0;
        st_.v["rate"] = reference_rate(t.numerics, s, p0);
        st_.summary["p0_kPa"] = p0 / kPa;
        if (std::abs(p0 - st_.v["sample_p0"]) > t.equilibrium.stress_tolerance * p0 ||
            !controlled_stress_reached(s, p0, t.equilibrium.stress_tolerance)) {
            start_isotropic_servo(p0, st_.v["rate"]);
            st_.v["consolidate_budget"] = double(s.step_count + t.equilibrium.max_steps);
            st_.phase = test_consolidate;
        } else {
            st_.phase = test_setup;
        }
    }

    void consolidate() {
        if (consolidation_chunk(st_.v["p0"], test().equilibrium,
                                (long long)st_.v["consolidate_budget"], "consolidation to p0"))
            st_.phase = test_setup;
    }

    void setup_test() {
        const TestSpec& t = test();
        Scene& s = scene();
        s.cell.h_ref = s.cell.h;
        start_budget();
        st_.v["t0"] = s.time;
        st_.v["n_test0"] = porosity(s);
        const double rate = st_.v["rate"], p0 = st_.v["p0"];
        auto& ctl = s.controller;
        ctl.enabled = true;
        ctl.max_strain_rate = 10 * rate;
        st_.series.emplace_back("main", test_columns());
        st_.summary["reference_strain_rate"] = rate;
        st_.summary["dt"] = s.dt();
        switch (t.kind) {
        case TestKind::drained:
        case TestKind::q_constant:
            // sigma2 = sigma3 = p0 held, eps1 at a constant rate (Figs. 7-8).
            ctl.axes[0] = AxisControl::rate(rate);
            ctl.axes[1] = AxisControl::stress_on_axis(1, p0);
            ctl.axes[2] = AxisControl::stress_on_axis(2, p0);
            break;
        case TestKind::undrained:
            // Isochoric: eps2 = eps3 = -eps1 / 2 (section 6.1).
            ctl.axes[0] = AxisControl::rate(rate);
            ctl.axes[1] = AxisControl::following(Vec3(-0.5, 0, 0));
            ctl.axes[2] = AxisControl::following(Vec3(-0.5, 0, 0));
            break;
        case TestKind::cyclic_undrained: {
            // Isochoric, q servo-controlled between +q_cyc and -q_cyc (section 6.3).
            const double q_cyc = t.q_cyc_ratio > 0 ? t.q_cyc_ratio * 2 * p0 : t.q_cyc;
            st_.v["q_cyc"] = q_cyc;
            st_.summary["q_cyc_kPa"] = q_cyc / kPa;
            st_.summary["cyclic_stress_ratio"] = q_cyc / (2 * p0);
            const double q_rate = t.q_rate > 0 ? t.q_rate : q_cyc * rate / 0.002;
            st_.v["q_rate"] = q_rate;
            st_.v["direction"] = 1;
            st_.v["half_cycles"] = 0;
            st_.v["eps1_min"] = 0;
            st_.v["eps1_max"] = 0;
            st_.v["p_min_cycle"] = p0;
            st_.v["du_max_cycle"] = 0;
            ctl.max_strain_rate = 50 * rate;
            ctl.axes[0] = AxisControl::combination(Vec3(1, -0.5, -0.5), 0.0, q_rate, s.time);
            ctl.axes[1] = AxisControl::following(Vec3(-0.5, 0, 0));
            ctl.axes[2] = AxisControl::following(Vec3(-0.5, 0, 0));
            st_.series.emplace_back("cycles",
                                    std::vector<std::string>{"cycle", "p_min_kPa", "p_end_kPa",
                                                             "du_max_kPa", "eps1_min", "eps1_max"});
            st_.v["record_dt"] = q_cyc / q_rate / 25;
            break;
        }
        case TestKind::proportional: {
            // eps1 driven through the turning points; sigma2 and sigma3 servo-controlled so
            // that b (Eq. 13) and p = p0 stay constant (Eqs. 14-15 are their solution).
            const double b = t.b;
            st_.v["turn"] = 0;
            ctl.axes[0] = AxisControl::rate(t.strain_turning_points[0] >= 0 ? rate : -rate);
            ctl.axes[1] = AxisControl::combination(Vec3(-b, 1, b - 1), 0.0);
            ctl.axes[2] = AxisControl::combination(Vec3::Constant(1.0 / 3), p0);
            break;
        }
        case TestKind::circular: {
            // Preliminary compression at constant p toward the start Lode angle (Eq. 17).
            const double i2_rate = t.i2_sigma * rate / 0.01;
            st_.v["i2_rate"] = i2_rate;
            // Default: one turn in the time of 10 % strain at the reference rate.
            st_.v["lode_rate"] = t.lode_rate > 0 ? t.lode_rate : 360.0 * rate / 0.1;
            st_.v["i2_now"] = 0;
            set_circular_targets(0, i2_rate, t.lode_start_deg, 0);
            break;
        }
        }
        record_test_row();
        st_.phase = test_main;
    }

    /// Eq. 17 targets with their time derivatives over the next chunk.
    void set_circular_targets(double i2, double i2_rate, double lode_deg, double lode_rate_deg) {
        Scene& s = scene();
        const double p0 = st_.v["p0"];
        const double k = std::sqrt(2.0 / 3.0);
        for (int a = 0; a < 3; ++a) {
            const double phi = (lode_deg - 120.0 * a) * pi / 180;
            const double target = p0 + k * i2 * std::cos(phi);
            const double rate =
                k * i2_rate * std::cos(phi) - k * i2 * std::sin(phi) * lode_rate_deg * pi / 180;
            s.controller.axes[a] = AxisControl::stress_on_axis(a, target, rate, s.time);
        }
    }

    StatePoint state_point() { return measure_state(scene(), st_.v["t0"], st_.v["rate"]); }

    void record_test_row() {
        const StatePoint sp = state_point();
        const double du = st_.v["p0"] - sp.sigma[2]; // total lateral stress held at p0
        st_.table("main").add(test_row(sp, du, st_.get("half_cycles") / 2));
        track_extremes(sp);
    }

    /// Accuracy of the constraints, measured over the whole test.
    void track_extremes(const StatePoint& sp) {
        const TestSpec& t = test();
        const double p0 = st_.v["p0"];
        auto worst = [&](const char* key, double value) {
            st_.v[key] = std::max(st_.get(key), value);
        };
        if (st_.table("main").rows() > 1) {
            worst("max_volume_change", std::abs(scene().cell.volume() / st_.get("v0", 1) - 1));
            if (t.kind == TestKind::drained ||
                (t.kind == TestKind::q_constant && st_.phase == test_main)) {
                worst("max_lateral_stress_error",
                      std::max(std::abs(sp.sigma[1] - p0), std::abs(sp.sigma[2] - p0)) / p0);
            }
            if (t.kind == TestKind::proportional) {
                worst("max_p_error", std::abs(sp.p - p0) / p0);
                // b relative to the deviator: |(s2 - s3) - b (s1 - s3)| / |s1 - s3|
                const double s13 = std::abs(sp.sigma[0] - sp.sigma[2]);
                if (s13 > 0.05 * p0)
                    worst("max_b_error", std::abs((sp.sigma[1] - sp.sigma[2]) -
                                                  t.b * (sp.sigma[0] - sp.sigma[2])) /
                                             s13);
            }
            if (t.kind == TestKind::circular && st_.phase == test_second) {
                worst("max_p_error", std::abs(sp.p - p0) / p0);
                worst("max_i2_error", std::abs(sp.i2 - t.i2_sigma) / t.i2_sigma);
            }
        } else {
            st_.v["v0"] = scene().cell.volume();
        }
    }

    bool record_due(double progress_measure, double total) {
        const double step = total / test().numerics.records;
        if (progress_measure >= st_.get("next_record")) {
            st_.v["next_record"] = progress_measure + step;
            return true;
        }
        return false;
    }

    void run_test_chunk() {
        // A test may shorten its next chunk to land on a target (q_constant); one chunk only.
        const double steps = st_.get("next_chunk_steps", chunk_steps);
        st_.v.erase("next_chunk_steps");
        st_.v["last_chunk_steps"] = steps;
        scene().run(static_cast<std::int64_t>(steps));
        const StatePoint sp = state_point();
        switch (test().kind) {
        case TestKind::drained:
        case TestKind::undrained:
            monotonic(sp);
            break;
        case TestKind::q_constant:
            q_constant(sp);
            break;
        case TestKind::cyclic_undrained:
            cyclic(sp);
            break;
        case TestKind::proportional:
            proportional(sp);
            break;
        case TestKind::circular:
            circular(sp);
            break;
        }
    }

    void monotonic(const StatePoint& sp) {
        const double emax = test().axial_strain_max;
        st_.v["progress"] = sp.eps[0] / emax;
        if (record_due(sp.eps[0], emax)) record_test_row();
        if (sp.eps[0] >= emax) finish_test();
    }

    void q_constant(const StatePoint& sp) {
        const TestSpec& t = test();
        const double rate = st_.v["rate"];
        if (st_.phase == test_main) {
            // Drained compression up to q = q_target.
            st_.v["progress"] = 0.3 * std::min(1.0, sp.q / t.q_target);
            if (sp.q < t.q_target) {
                if (record_due(sp.q, t.q_target * 3)) record_test_row();
                // A chunk raises q by several percent on a fast small sample: the chunk that
                // would pass the target is cut to the steps that the last chunk's pace needs
                // to reach it, so that the constant-q path starts at q_target, not above it.
                const double dq_per_step =
                    (sp.q - st_.get("q_prev", sp.q)) / st_.get("last_chunk_steps", chunk_steps);
                st_.v["q_prev"] = sp.q;
                if (dq_per_step > 0 && sp.q + dq_per_step * chunk_steps > t.q_target)
                    st_.v["next_chunk_steps"] =
                        std::max(1.0, std::ceil((t.q_target - sp.q) / dq_per_step));
                return;
            }
            record_test_row();
            // Eq. 18: all three stresses decrease at the same rate c < 0, q constant.
            const double c = t.stress_rate < 0 ? t.stress_rate : -st_.v["p0"] * rate;
            st_.v["c"] = c;
            auto& ctl = scene().controller;
            ctl.max_strain_rate = 2 * t.collapse_strain_rate_factor * rate;
            for (int a = 0; a < 3; ++a)
                ctl.axes[a] = AxisControl::stress_on_axis(
                    a, a == 0 ? st_.v["p0"] + t.q_target : st_.v["p0"], c, scene().time);
            st_.v["eps1_b"] = sp.eps[0];
            st_.v["time_b"] = scene().time;
            st_.v["epsv_min"] = sp.eps_v;
            store_peak(sp);
            st_.v["next_record"] = 0;
            st_.phase = test_second;
            return;
        }
        // Collapse: the axial strain rate runs away (the servo can no longer hold q).
        const double eps1_rate = (sp.eps[0] - st_.get("eps1_prev", sp.eps[0])) /
                                 (scene().time - st_.get("time_prev", scene().time - 1));
        st_.v["eps1_prev"] = sp.eps[0];
        st_.v["time_prev"] = scene().time;
        const double p0 = st_.v["p0"];
        st_.v["progress"] = 0.3 + 0.7 * std::min(1.0, (p0 - sp.p) / p0);
        if (record_due(p0 - sp.p, p0)) record_test_row();
        if (sp.eps_v < st_.v["epsv_min"]) {
            st_.v["epsv_min"] = sp.eps_v;
            store_peak(sp);
        }
        // Collapse (Fig. 12): past the dilation peak the axial strain runs away while q is held;
        // either the axial strain rate exceeds collapse_strain_rate_factor x the reference rate,
        // or eps1 has grown by collapse_strain since the dilation peak.
        const double eps1_peak = st_.summary["dilation_peak"]["eps1"].get<double>();
        const bool collapsed = eps1_rate > t.collapse_strain_rate_factor * st_.v["rate"] ||
                               sp.eps[0] - eps1_peak > t.collapse_strain;
        if (collapsed || sp.eps[0] >= t.axial_strain_max || sp.p < 0.01 * p0) {
            st_.summary["collapsed"] = collapsed;
            st_.summary["state_at_collapse"] = {{"p_kPa", sp.p / kPa},
                                                {"q_kPa", sp.q / kPa},
                                                {"eps1", sp.eps[0]},
                                                {"eps_v", sp.eps_v}};
            finish_test();
        }
    }

    void store_peak(const StatePoint& sp) {
        st_.summary["dilation_peak"] = {
            {"p_kPa", sp.p / kPa}, {"q_kPa", sp.q / kPa}, {"eps1", sp.eps[0]}, {"eps_v", sp.eps_v}};
    }

    void cyclic(const StatePoint& sp) {
        const TestSpec& t = test();
        Scene& s = scene();
        const double p0 = st_.v["p0"];
        const double du = p0 - sp.sigma[2];
        auto& axis = s.controller.axes[0];
        // The target q ramps at q_rate toward +-q_cyc, then holds until q gets there.
        const double dir = st_.v["direction"], q_cyc = st_.v["q_cyc"];
        const double target = axis.target_at(s.time);
        if (dir * target >= q_cyc) {
            axis = AxisControl::combination(Vec3(1, -0.5, -0.5), dir * q_cyc, 0.0, s.time);
        }
        st_.v["eps1_min"] = std::min(st_.v["eps1_min"], sp.eps[0]);
        st_.v["eps1_max"] = std::max(st_.v["eps1_max"], sp.eps[0]);
        st_.v["p_min_cycle"] = std::min(st_.v["p_min_cycle"], sp.p);
        st_.v["du_max_cycle"] = std::max(st_.v["du_max_cycle"], du);
        if (dir * sp.q >= q_cyc * 0.999) {
            // Reversal.
            st_.v["direction"] = -dir;
            st_.v["half_cycles"] += 1;
            axis =
                AxisControl::combination(Vec3(1, -0.5, -0.5), sp.q, -dir * st_.v["q_rate"], s.time);
            if (dir < 0) {
                // A full cycle (compression then extension) is complete.
                st_.table("cycles").add({st_.v["half_cycles"] / 2, st_.v["p_min_cycle"] / kPa,
                                         sp.p / kPa, st_.v["du_max_cycle"] / kPa, st_.v["eps1_min"],
                                         st_.v["eps1_max"]});
                st_.v["p_min_cycle"] = sp.p;
                st_.v["du_max_cycle"] = du;
                st_.v["da_strain"] = st_.v["eps1_max"] - st_.v["eps1_min"];
                st_.v["eps1_min"] = sp.eps[0];
                st_.v["eps1_max"] = sp.eps[0];
            }
        }
        const double cycles = st_.v["half_cycles"] / 2;
        st_.v["progress"] = std::max(cycles / double(t.max_cycles), 1 - sp.p / p0);
        if (s.time - st_.v["t0"] >= st_.get("next_record_time")) {
            st_.v["next_record_time"] = s.time - st_.v["t0"] + st_.v["record_dt"];
            record_test_row();
        }
        if (!st_.summary.contains("instability") && std::abs(sp.eps[0]) > t.instability_strain)
            st_.summary["instability"] = {{"p_kPa", sp.p / kPa},
                                          {"du_kPa", du / kPa},
                                          {"cycle", cycles},
                                          {"eps1", sp.eps[0]}};
        const double da = std::max(st_.get("da_strain"), st_.v["eps1_max"] - st_.v["eps1_min"]);
        const bool by_p = sp.p < t.liquefaction_p_ratio * p0;
        const bool by_da =
            t.liquefaction_double_amplitude > 0 && da >= t.liquefaction_double_amplitude;
        const bool runaway = std::abs(sp.eps[0]) > 0.3;
        if (by_p || by_da || runaway) {
            record_test_row();
            st_.summary["liquefied"] = true;
            st_.summary["liquefaction_criterion"] =
                by_p ? "p_ratio" : (by_da ? "double_amplitude" : "strain_runaway");
            st_.summary["N_liq"] = cycles;
            finish_test();
        } else if (cycles >= double(t.max_cycles)) {
            st_.summary["liquefied"] = false;
            st_.summary["N_liq"] = nullptr; // "no liquefaction", not N = cap
            st_.summary["cycles_run"] = cycles;
            finish_test();
        }
    }

    void proportional(const StatePoint& sp) {
        const TestSpec& t = test();
        const auto& turns = t.strain_turning_points;
        std::size_t k = static_cast<std::size_t>(st_.v["turn"]);
        const double goal = turns[k];
        const double prev = k == 0 ? 0.0 : turns[k - 1];
        const bool up = goal >= prev;
        // Progress along the strain path: legs done, plus the part of the current one.
        double total = 0, done = std::abs(sp.eps[0] - prev);
        for (std::size_t i = 0; i < turns.size(); ++i) {
            const double leg = std::abs(turns[i] - (i ? turns[i - 1] : 0.0));
            total += leg;
            if (i < k) done += leg;
        }
        st_.v["progress"] = done / total;
        if (record_due(done, total)) record_test_row();
        if ((up && sp.eps[0] >= goal) || (!up && sp.eps[0] <= goal)) {
            record_test_row();
            if (k + 1 == turns.size()) {
                finish_test();
                return;
            }
            st_.v["turn"] = double(k + 1);
            scene().controller.axes[0] =
                AxisControl::rate(turns[k + 1] >= goal ? st_.v["rate"] : -st_.v["rate"]);
        }
    }

    void circular(const StatePoint& sp) {
        const TestSpec& t = test();
        const double dt_chunk = chunk_steps * scene().dt();
        if (st_.phase == test_main) {
            double i2 = st_.v["i2_now"] + st_.v["i2_rate"] * dt_chunk;
            st_.v["progress"] = 0.1 * std::min(1.0, sp.i2 / t.i2_sigma);
            if (record_due(sp.i2, t.i2_sigma * 10)) record_test_row();
            if (i2 >= t.i2_sigma) {
                i2 = t.i2_sigma;
                if (std::abs(sp.i2 - t.i2_sigma) < 0.01 * t.i2_sigma) {
                    st_.v["lode_now"] = t.lode_start_deg;
                    st_.v["next_record"] = 0;
                    st_.phase = test_second;
                    record_test_row();
                }
            }
            st_.v["i2_now"] = i2;
            set_circular_targets(i2, i2 < t.i2_sigma ? st_.v["i2_rate"] : 0.0, t.lode_start_deg, 0);
            return;
        }
        const double lode = st_.v["lode_now"] + st_.v["lode_rate"] * dt_chunk;
        st_.v["lode_now"] = lode;
        const double span = t.lode_end_deg - t.lode_start_deg;
        st_.v["progress"] = 0.1 + 0.9 * (lode - t.lode_start_deg) / span;
        if (record_due(lode - t.lode_start_deg, span)) record_test_row();
        if (lode >= t.lode_end_deg) {
            finish_test();
            return;
        }
        set_circular_targets(t.i2_sigma, 0.0, lode, st_.v["lode_rate"]);
    }

    void finish_test() {
        record_test_row();
        const Series& m = st_.table("main");
        const auto& q = m.column("q_kPa");
        const auto& eps1 = m.column("eps1");
        const auto& epsv = m.column("eps_v");
        std::size_t ipk = 0;
        for (std::size_t i = 0; i < q.size(); ++i)
            if (q[i] > q[ipk]) ipk = i;
        std::size_t iv = 0;
        for (std::size_t i = 0; i < epsv.size(); ++i)
            if (epsv[i] > epsv[iv]) iv = i;
        auto& sm = st_.summary;
        sm["q_peak_kPa"] = q[ipk];
        sm["eps1_at_q_peak"] = eps1[ipk];
        sm["p_at_q_peak_kPa"] = m.column("p_kPa")[ipk];
        sm["q_end_kPa"] = q.back();
        sm["p_end_kPa"] = m.column("p_kPa").back();
        sm["eps1_end"] = eps1.back();
        sm["eps_v_end"] = epsv.back();
        sm["eps_v_max_contraction"] = epsv[iv];
        sm["e_end"] = m.column("e").back();
        sm["steps"] = scene().step_count;
        store_energy_summary("energy");
        for (const char* key : {"max_volume_change", "max_lateral_stress_error", "max_p_error",
                                "max_b_error", "max_i2_error"})
            if (st_.v.count(key)) sm[key] = st_.v[key];
        st_.phase = test_done;
    }

    // ---------------------------------------------------------------- progress

    double fraction() const {
        const bool embedded =
            !spec_.generation && (test().sample.source == SampleSource::generate ||
                                  test().sample.source == SampleSource::packing);
        const double gen_weight = spec_.generation ? 1.0 : (embedded ? 0.3 : 0.0);
        double g = 0;
        switch (st_.phase) {
        case gen_cloud:
            g = 0;
            break;
        case gen_step1: {
            const double n0 = st_.get("n_start", 1), nt = generation().target_porosity;
            g = 0.6 * std::clamp((n0 - porosity(*st_.scene)) / (n0 - nt), 0.0, 1.0);
            break;
        }
        case gen_step2:
            g = 0.6 + 0.2 * std::clamp((st_.scene->time - st_.get("t2_start")) /
                                           st_.get("t2_duration", 1),
                                       0.0, 1.0);
            break;
        case gen_step3:
            g = 0.9;
            break;
        default:
            g = 1;
            break;
        }
        if (spec_.generation) return st_.phase == gen_done ? 1.0 : g;
        if (st_.phase < test_acquire) return gen_weight * g;
        if (st_.phase == test_done) return 1.0;
        return gen_weight + (1 - gen_weight) * std::clamp(st_.get("progress"), 0.0, 1.0);
    }

    std::string stage() const {
        switch (st_.phase) {
        case gen_cloud:
            return "cloud";
        case gen_step1:
            return "generation step 1: compression to n_t";
        case gen_step2:
            return "generation step 2: adhesion reduction";
        case gen_step3:
            return "generation step 3: consolidation to p0";
        case test_acquire:
            return "loading sample";
        case test_consolidate:
            return "consolidation to p0";
        case test_setup:
            return "setup";
        case test_main:
        case test_second:
            return to_string(test().kind);
        default:
            return "done";
        }
    }

    const JobSpec& spec_;
    const JobHooks& hooks_;
    JobState st_;
    double start_fraction_ = 0;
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
