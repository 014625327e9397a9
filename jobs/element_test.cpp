#include "jobs/element_test.hpp"

#include "engine/checkpoint.hpp"
#include "engine/measure.hpp"
#include "engine/spatial_order.hpp"
#include "jobs/generation.hpp"
#include "jobs/snapshot.hpp"

#include <algorithm>
#include <cmath>

namespace vsl::jobs {

ElementTest::ElementTest(JobContext& c) : c_(c), path_(make_loading_path(c.test().kind)) {}

void ElementTest::acquire() {
    const TestSpec& t = spec();
    switch (t.sample.source) {
    case SampleSource::generate:
        c_.st.phase = gen_cloud;
        return;
    case SampleSource::id:
    case SampleSource::job: {
        const bool by_job = t.sample.source == SampleSource::job;
        const auto& load = by_job ? c_.hooks.load_job_sample : c_.hooks.load_sample;
        const std::string field = by_job ? "sample.job" : "sample.id";
        if (!load) throw JobError(field + ": no sample store available");
        SampleOutput o;
        try {
            o = load(t.sample.id);
        } catch (const std::out_of_range&) {
            throw JobError(field + ": no sample " + (by_job ? "made by job " : "with id ") +
                           std::to_string(t.sample.id));
        }
        c_.st.scene = std::make_unique<Scene>(load_checkpoint(o.state));
        c_.st.summary["sample"] = o.meta;
        vars().test.sample_p0 = o.meta.value("p0_kPa", mean_stress(scene()) / kPa) * kPa;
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
            c_.st.scene = std::make_unique<Scene>(cell, p.positions, p.radii, g.contact,
                                                  integrator_from(g.numerics));
        } catch (const std::invalid_argument& e) {
            throw JobError(std::string("sample.packing: ") + e.what());
        }
        vars().rate = reference_rate(g.numerics, scene(), g.p0);
        add_generation_series(c_);
        start_consolidation_to_p0(c_, g); // imported packings are consolidated to p0 like step 3
        return;
    }
    }
}

void ElementTest::after_sample_acquired() {
    const TestSpec& t = spec();
    Scene& s = scene();
    TestVars& v = vars().test;
    // A stored sample says its p0; a generated or imported one was consolidated to the
    // generation's.
    if (!v.sample_p0) v.sample_p0 = c_.generation().p0;
    if (t.contact) s.set_contact_params(*t.contact);
    const double p0 = t.p0.value_or(*v.sample_p0);
    v.step0 = s.step_count;
    c_.st.summary["rotational_inertia_scale"] = set_test_integrator(s, t.numerics, p0, t);
    c_.start_budget();
    v.p0 = p0;
    vars().rate = reference_rate(t.numerics, s, p0);
    c_.st.summary["p0_kPa"] = p0 / kPa;
    if (std::abs(p0 - *v.sample_p0) > t.equilibrium.stress_tolerance * p0 ||
        !controlled_stress_reached(s, p0, t.equilibrium.stress_tolerance)) {
        c_.start_isotropic_servo(p0, vars().rate);
        v.consolidation_budget = s.step_count + t.equilibrium.max_steps;
        c_.st.phase = test_consolidate;
    } else {
        c_.st.phase = test_setup;
    }
}

void ElementTest::consolidate() {
    if (c_.consolidation_chunk(vars().test.p0, spec().equilibrium, vars().test.consolidation_budget,
                               "consolidation to p0"))
        c_.st.phase = test_setup;
}

void ElementTest::setup() {
    Scene& s = scene();
    s.cell.h_ref = s.cell.h;
    c_.start_budget();
    vars().test.t0 = s.time;
    vars().test.n_test0 = porosity(s);
    const double rate = vars().rate, p0 = vars().test.p0;
    auto& ctl = s.controller;
    ctl.enabled = true;
    ctl.max_strain_rate = 10 * rate;
    c_.st.series.emplace_back("main", test_columns());
    c_.st.summary["reference_strain_rate"] = rate;
    c_.st.summary["dt"] = s.dt();
    path_->setup(*this, rate, p0);
    record_row();
    c_.st.phase = test_main;
}

void ElementTest::chunk() {
    // A path may shorten its next chunk to land on a target (q_constant); one chunk only.
    TestVars& v = vars().test;
    const std::int64_t steps = v.next_chunk_steps.value_or(chunk_steps);
    v.next_chunk_steps.reset();
    v.last_chunk_steps = steps;
    scene().run(steps);
    path_->chunk(*this, state_point());
}

StatePoint ElementTest::state_point() {
    return measure_state(scene(), vars().test.t0, vars().rate);
}

void ElementTest::record_row() {
    const StatePoint sp = state_point();
    const double du = vars().test.p0 - sp.sigma[2]; // total lateral stress held at p0
    c_.st.table("main").add(test_row(sp, du, path_->cycles(*this)));
    track_extremes(sp);
    snapshot_if_due();
}

void ElementTest::snapshot_if_due() {
    if (!c_.hooks.snapshot) return;
    if (finishing_) return take_snapshot();
    // unset here only where no executor chose (a bare run_job): the spec's default
    const int asked = spec().snapshots.value_or(default_snapshots);
    const int n = snapshots_within_budget(asked, scene().particles.size());
    TestVars& v = vars().test;
    if (n == 0 || v.next_snapshot > n) return;
    // Snapshot k of n at progress k / (n + 1), the 0th at the first row (before loading). None
    // at a progress of 1: the end is next, whose row repeats the state of the row before it.
    const double progress = std::clamp(v.progress, 0.0, 1.0);
    if (v.next_snapshot > 0 && (progress >= 1 || progress * (n + 1) < double(v.next_snapshot)))
        return;
    v.next_snapshot = static_cast<std::int64_t>(std::floor(progress * (n + 1))) + 1;
    take_snapshot();
}

void ElementTest::take_snapshot() {
    const Series& m = c_.st.table("main");
    SnapshotOutput o;
    o.record = static_cast<std::int64_t>(m.rows()) - 1;
    o.axial_strain = m.column("eps1").back();
    o.time_s = scene().time - vars().test.t0;
    o.end = finishing_;
    o.bytes = encode_snapshot(snapshot_of(scene()));
    c_.hooks.snapshot(o);
}

/// Accuracy of the constraints, measured over the whole test.
void ElementTest::track_extremes(const StatePoint& sp) {
    if (c_.st.table("main").rows() > 1) {
        worst(vars().errors.max_volume_change,
              std::abs(scene().cell.volume() / vars().test.v0 - 1));
        path_->extremes(*this, sp);
    } else {
        vars().test.v0 = scene().cell.volume();
    }
}

bool ElementTest::record_due(double progress_measure, double total) {
    const double step = total / spec().numerics.records;
    if (progress_measure >= vars().test.next_record) {
        vars().test.next_record = progress_measure + step;
        return true;
    }
    return false;
}

void ElementTest::finish() {
    finishing_ = true;
    record_row();
    const Series& m = c_.st.table("main");
    const auto& q = m.column("q_kPa");
    const auto& eps1 = m.column("eps1");
    const auto& epsv = m.column("eps_v");
    std::size_t ipk = 0;
    for (std::size_t i = 0; i < q.size(); ++i)
        if (q[i] > q[ipk]) ipk = i;
    std::size_t iv = 0;
    for (std::size_t i = 0; i < epsv.size(); ++i)
        if (epsv[i] > epsv[iv]) iv = i;
    auto& sm = c_.st.summary;
    sm["q_peak_kPa"] = q[ipk];
    sm["eps1_at_q_peak"] = eps1[ipk];
    sm["p_at_q_peak_kPa"] = m.column("p_kPa")[ipk];
    sm["q_end_kPa"] = q.back();
    sm["p_end_kPa"] = m.column("p_kPa").back();
    // The lowest mean stress along the test: for a loose undrained test, how near it came to
    // static liquefaction (the protocol study's lowest p'/p0).
    const auto& p = m.column("p_kPa");
    sm["p_min_kPa"] = *std::min_element(p.begin(), p.end());
    sm["eps1_end"] = eps1.back();
    sm["eps_v_end"] = epsv.back();
    sm["eps_v_max_contraction"] = epsv[iv];
    sm["e_end"] = m.column("e").back();
    sm["steps"] = scene().step_count - vars().test.step0;
    c_.store_energy_summary("energy");
    const ConstraintErrors& e = vars().errors;
    const std::pair<const char*, const std::optional<double>*> errors[] = {
        {"max_volume_change", &e.max_volume_change},
        {"max_lateral_stress_error", &e.max_lateral_stress_error},
        {"max_p_error", &e.max_p_error},
        {"max_b_error", &e.max_b_error},
        {"max_i2_error", &e.max_i2_error},
        {"max_stress_error", &e.max_stress_error}};
    for (const auto& [key, value] : errors)
        if (*value) sm[key] = **value;
    c_.st.phase = test_done;
}

} // namespace vsl::jobs
