#include "jobs/job_context.hpp"

#include "engine/critical_step.hpp"
#include "engine/measure.hpp"

#include <algorithm>
#include <cmath>

namespace vsl::jobs {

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
    ip.rotational_inertia_scale = n.rotational_inertia_scale > 0 ? n.rotational_inertia_scale : 1;
    ip.skin_factor = n.skin_factor;
    ip.threads = n.threads;
    return ip;
}

namespace {

/// Whether a test's path can lose stability (static or cyclic liquefaction, q-constant
/// collapse; a program's constant-volume or cyclic stage).
bool can_collapse(const TestSpec& t) {
    return t.kind == TestKind::undrained || t.kind == TestKind::q_constant ||
           t.kind == TestKind::cyclic_undrained ||
           (t.kind == TestKind::program && program_may_collapse(t.program));
}

/// The derived factor on the moments of inertia of a test's scene (its spins unscaled).
double derived_spin_scale(const Scene& s, const Numerics& n, double p0, const TestSpec& test) {
    if (can_collapse(test)) return 1;
    const IntegratorParams& ip = s.integrator_params();
    const double inertial =
        reference_rate(n, s, p0) * mean_diameter(s) * std::sqrt(ip.density * ip.density_scale / p0);
    const double cap = std::pow(spin_inertial_number_max / inertial, 2);
    return std::clamp(
        rotational_inertia_balance(s.particles, s.contacts, s.cell, s.contact_params()), 1.0,
        std::max(1.0, cap));
}

} // namespace

double set_test_integrator(Scene& s, const Numerics& n, double p0, const TestSpec& test) {
    IntegratorParams ip = integrator_from(n);
    ip.rotational_inertia_scale = 1;
    s.set_integrator_params(ip);
    const double unscaled = s.linear_critical_time_step();
    ip.rotational_inertia_scale = n.rotational_inertia_scale > 0
                                      ? n.rotational_inertia_scale
                                      : derived_spin_scale(s, n, p0, test);
    if (ip.rotational_inertia_scale != 1) s.set_integrator_params(ip);
    const double scaled = s.linear_critical_time_step();
    if (unscaled > 0 && scaled > unscaled)
        s.controller.gain = std::min(1.0, CellController{}.gain * scaled / unscaled);
    return ip.rotational_inertia_scale;
}

double reference_rate(const Numerics& n, const Scene& s, double p) {
    if (n.strain_rate > 0) return n.strain_rate;
    const double rho = s.integrator_params().density * s.integrator_params().density_scale;
    return n.inertial_number * std::sqrt(p / rho) / mean_diameter(s);
}

bool controlled_stress_reached(const Scene& s, double p0, double tol) {
    const Vec3 d = s.stress().diagonal();
    for (int a = 0; a < 3; ++a)
        if (std::abs(d[a] - p0) > tol * p0) return false;
    return true;
}

const Numerics& JobContext::num() const {
    return spec.generation ? spec.generation->numerics
                           : (st.phase < test_acquire ? spec.test->sample.generate.numerics
                                                      : spec.test->numerics);
}

void JobContext::start_budget() {
    scene().set_track_energy(num().track_energy);
    if (!num().track_energy) return;
    start_energy_budget(scene());
    EnergyWatchVars& e = vars().energy;
    e.chunks = 0;
    e.kinetic_ref = kinetic_energy(scene());
    e.work_ref = 0;
    e.elastic_ref = energy_budget(scene()).elastic;
}

void JobContext::store_energy_summary(const char* key) {
    if (!scene().track_energy()) return;
    const EnergyBudget b = energy_budget(scene());
    st.summary[key] = {{"boundary_work_J", b.boundary_work},
                       {"elastic_change_J", b.elastic_change},
                       {"kinetic_change_J", b.kinetic_change},
                       {"dissipated_J", b.dissipated},
                       {"relative_error", b.relative_error}};
}

void JobContext::start_isotropic_servo(double p0, double rate) {
    auto& ctl = scene().controller;
    ctl.enabled = true;
    ctl.max_strain_rate = rate;
    for (int a = 0; a < 3; ++a) ctl.axes[a] = AxisControl::stress_on_axis(a, p0);
}

bool JobContext::consolidation_chunk(double p0, const Equilibrium& eq, long long step_budget,
                                     const char* what) {
    scene().run(chunk_steps);
    const bool at_stress = controlled_stress_reached(scene(), p0, eq.stress_tolerance);
    if (at_stress && unbalanced_force_ratio(scene()) < eq.unbalanced) return true;
    if (scene().step_count > step_budget)
        throw JobError(std::string(what) + ": no equilibrium within equilibrium.max_steps (p = " +
                       std::to_string(mean_stress(scene()) / kPa) +
                       " kPa, unbalanced = " + std::to_string(unbalanced_force_ratio(scene())) +
                       "); raise max_steps or relax equilibrium.unbalanced");
    return false;
}

} // namespace vsl::jobs
