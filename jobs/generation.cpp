#include "jobs/generation.hpp"

#include "engine/checkpoint.hpp"
#include "engine/cloud.hpp"
#include "engine/measure.hpp"

#include <algorithm>
#include <cmath>

namespace vsl::jobs {

namespace {

/// Whether the sample is an imported packing (consolidated to p0, not generated).
bool imported(const JobContext& c) {
    return !c.is_generation() && c.test().sample.source == SampleSource::packing;
}

/// The cloud: spheres of the size distribution at random in a cell at cloud_porosity, with the
/// contact law of step 1 (mu = 0, adhesion sigma_A) and the cell strained at the reference rate.
void make_cloud(JobContext& c, const GenerationSpec& g) {
    Rng rng(g.seed);
    const GradingReading reading = g.protocol.grading;
    const SizeDistribution psd =
        g.psd.empty() ? SizeDistribution::hostun_rf(reading) : SizeDistribution(g.psd, reading);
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
    cp.adhesion_lost_at_slip = g.protocol.adhesion_lost_at_first_slip;
    if (!g.protocol.rolling_in_steps_1_2) cp.alpha_r = cp.eta_r = 0; // Eqs. 7-8 off until step 3
    try {
        c.st.scene =
            std::make_unique<Scene>(cell, p.positions, p.radii, cp, integrator_from(g.numerics));
    } catch (const std::invalid_argument& e) {
        throw JobError(std::string("generation: ") + e.what());
    }
    c.scene().rng = rng;
    c.start_budget();
    const double rate = reference_rate(g.numerics, c.scene(), g.p0);
    c.vars().rate = rate;
    c.vars().generation.n_start = porosity(c.scene());
    c.scene().controller.enabled = true;
    for (auto& a : c.scene().controller.axes) a = AxisControl::rate(rate);
    add_generation_series(c);
    c.st.phase = gen_compression;
}

void record_generation(JobContext& c, int step) {
    const Scene& s = c.scene();
    const Connectivity k = connectivity(s);
    c.st.table("generation")
        .add({double(step), s.time, porosity(s), mean_stress(s) / kPa, k.z, k.z_m,
              s.contact_params().sigma_adhesion / kPa, unbalanced_force_ratio(s)});
}

void maybe_record_generation(JobContext& c, int step) {
    if (c.scene().step_count % (chunk_steps * 20) == 0) record_generation(c, step);
}

/// Step 1: strain-controlled isotropic compression (mu = 0, adhesion on) until n <= n_t; the
/// mean pressure may rise above p0 meanwhile.
void compress_to_target_porosity(JobContext& c, const GenerationSpec& g) {
    Scene& s = c.scene();
    s.run(chunk_steps);
    maybe_record_generation(c, 1);
    const double n = porosity(s);
    if (mean_stress(s) > 1000 * g.p0)
        throw JobError("generation step 1: the mean stress exceeds 1000 p0 before reaching "
                       "target_porosity (n = " +
                       std::to_string(n) +
                       "); target_porosity is below what this PSD can reach: raise it");
    if (s.step_count > g.equilibrium.max_steps)
        throw JobError("generation step 1 did not reach target_porosity within "
                       "equilibrium.max_steps");
    if (!(n <= g.target_porosity)) return; // (a NaN porosity goes on, to the watchdog)
    record_generation(c, 1);
    c.st.summary["step1"] = {{"n", n},
                             {"p_kPa", mean_stress(s) / kPa},
                             {"z", connectivity(s).z},
                             {"steps", s.step_count}};
    // Step 2: fixed volume, adhesion decreasing linearly over the time needed to strain the
    // sample by protocol.adhesion_ramp_strain (2 %) at the reference rate.
    for (auto& a : s.controller.axes) a = AxisControl::rate(0.0);
    GenerationVars& v = c.vars().generation;
    v.t2_start = s.time;
    v.t2_duration = g.protocol.adhesion_ramp_strain / c.vars().rate;
    c.start_budget();
    c.st.phase =
        g.adhesion > 0 && mean_stress(s) > g.p0 ? gen_adhesion_reduction : gen_consolidation;
    if (c.st.phase == gen_consolidation) start_consolidation_to_p0(c, g);
}

/// Step 2: the adhesion falls linearly at fixed volume, and the mean pressure with it, until
/// sigma_A = 0 or p = p0.
void reduce_adhesion(JobContext& c, const GenerationSpec& g) {
    Scene& s = c.scene();
    const GenerationVars& v = c.vars().generation;
    const double f = (s.time - v.t2_start) / v.t2_duration;
    ContactParams cp = s.contact_params();
    cp.sigma_adhesion = std::max(0.0, g.adhesion * (1 - f));
    s.set_contact_params(cp);
    s.run(chunk_steps);
    maybe_record_generation(c, 2);
    if (cp.sigma_adhesion == 0 || mean_stress(s) <= g.p0) {
        record_generation(c, 2);
        c.st.summary["step2"] = {{"sigma_A_end_kPa", cp.sigma_adhesion / kPa},
                                 {"p_kPa", mean_stress(s) / kPa},
                                 {"z", connectivity(s).z}};
        start_consolidation_to_p0(c, g);
    }
}

/// Describes the consolidated sample: its initial state n0, e0, z0, zm0 at p0 (end of 4.1).
SampleOutput describe_sample(JobContext& c, const GenerationSpec& g) {
    Scene& s = c.scene();
    s.controller.enabled = false;
    for (auto& v : s.particles.vel) v.setZero();
    for (auto& w : s.particles.angvel) w.setZero();
    s.cell.vel_grad.setZero();
    const Connectivity k = connectivity(s);
    const Microstructure m = microstructure(s);
    const double n0 = porosity(s);
    SampleOutput o;
    o.meta = {{"n0", n0},
              {"e0", n0 / (1 - n0)},
              {"z0", k.z},
              {"zm0", k.z_m},
              {"p0_kPa", g.p0 / kPa},
              {"p_kPa", mean_stress(s) / kPa},
              {"unbalanced", unbalanced_force_ratio(s)},
              {"spheres", s.particles.size()},
              {"d_mean_mm", mean_diameter(s) * 1e3},
              {"microstructure",
               {{"rattlers", m.rattlers},
                {"single_contact", m.single_contact},
                {"strong_contacts", m.strong_contacts},
                {"fabric_anisotropy", m.anisotropy}}},
              {"steps", s.step_count}};
    // An imported packing was only consolidated: it has no seed, target porosity or adhesion
    // of its own, and its summary must not echo the generation's defaults for them.
    if (imported(c)) {
        o.meta["source"] = "packing";
    } else {
        o.meta["seed"] = g.seed;
        o.meta["target_porosity"] = g.target_porosity;
        o.meta["adhesion_kPa"] = g.adhesion / kPa;
    }
    o.state = save_checkpoint(s);
    return o;
}

/// Stores the sample in the state (a generation job's output, or a test's sample).
void finish_generation(JobContext& c, const GenerationSpec& g) {
    c.store_energy_summary(imported(c) ? "consolidation_energy" : "generation_energy");
    SampleOutput o = describe_sample(c, g);
    c.st.summary["sample"] = o.meta;
    for (auto it = o.meta.begin(); it != o.meta.end(); ++it) c.st.summary[it.key()] = it.value();
    c.st.sample = std::move(o);
    c.st.phase = gen_done;
}

/// Step 3: stress-controlled isotropic compression to p0 until equilibrium.
void consolidate_to_p0(JobContext& c, const GenerationSpec& g) {
    GenerationVars& v = c.vars().generation;
    if (!v.consolidation_budget)
        v.consolidation_budget = c.scene().step_count + g.equilibrium.max_steps;
    const bool done = c.consolidation_chunk(v.p_target, g.equilibrium, *v.consolidation_budget,
                                            "generation step 3");
    maybe_record_generation(c, 3);
    if (done) {
        record_generation(c, 3);
        v.consolidation_budget.reset();
        finish_generation(c, g);
    }
}

} // namespace

void add_generation_series(JobContext& c) {
    c.st.series.emplace_back("generation",
                             std::vector<std::string>{"step", "time", "n", "p_kPa", "z", "zm",
                                                      "sigma_A_kPa", "unbalanced"});
}

void start_consolidation_to_p0(JobContext& c, const GenerationSpec& g) {
    ContactParams cp = g.contact; // nominal friction (Eq. 4 unless constant), no adhesion
    cp.sigma_adhesion = 0;
    if (g.protocol.step3_constant_mu) {
        cp.use_constant_mu = true;
        cp.constant_mu = *g.protocol.step3_constant_mu;
    }
    c.scene().set_contact_params(cp);
    c.start_budget();
    c.start_isotropic_servo(g.p0, c.vars().rate);
    c.vars().generation.p_target = g.p0;
    c.st.phase = gen_consolidation;
}

void advance_generation(JobContext& c) {
    const GenerationSpec& g = c.generation();
    switch (c.st.phase) {
    case gen_cloud:
        make_cloud(c, g);
        break;
    case gen_compression:
        compress_to_target_porosity(c, g);
        break;
    case gen_adhesion_reduction:
        reduce_adhesion(c, g);
        break;
    case gen_consolidation:
        consolidate_to_p0(c, g);
        break;
    default:
        throw JobError("internal: phase " + std::to_string(c.st.phase) + " is not generation");
    }
}

double equilibrium_progress(double stress_off, double unbalanced, const Equilibrium& eq) {
    auto closeness = [](double off, double tol) {
        return off <= tol ? 1.0 : std::clamp(std::log(off) / std::log(tol), 0.0, 1.0);
    };
    return std::min(closeness(stress_off, eq.stress_tolerance),
                    closeness(unbalanced, eq.unbalanced));
}

double generation_progress(const JobContext& c) {
    // Step 1 is measured by the porosity, step 2 by its time, step 3 by how near equilibrium;
    // step 1 takes some nine tenths of the steps (jobs/progress_share.cpp).
    const GenerationVars& v = c.st.vars.generation;
    switch (c.st.phase) {
    case gen_cloud:
        return 0;
    case gen_compression: {
        const double n0 = v.n_start, nt = c.generation().target_porosity;
        return 0.9 * std::clamp((n0 - porosity(*c.st.scene)) / (n0 - nt), 0.0, 1.0);
    }
    case gen_adhesion_reduction:
        return 0.9 + 0.05 * std::clamp((c.st.scene->time - v.t2_start) / v.t2_duration, 0.0, 1.0);
    case gen_consolidation: {
        // Step 3 ends when every axis is within stress_tolerance of p0 and the unbalanced force
        // ratio is below its threshold: each measured on a log scale from 1 (far off) to its
        // tolerance, the laggard of the two. The runner never reports it backwards.
        const Scene& s = *c.st.scene;
        double stress_off = 0;
        for (int a = 0; a < 3; ++a)
            stress_off = std::max(stress_off, std::abs(s.stress()(a, a) - v.p_target) / v.p_target);
        return 0.95 + 0.05 * equilibrium_progress(stress_off, unbalanced_force_ratio(s),
                                                  c.generation().equilibrium);
    }
    default:
        return 1;
    }
}

} // namespace vsl::jobs
