#include "engine/stable_step.hpp"

#include "engine/measure.hpp"

#include <algorithm>
#include <cmath>

namespace vsl {

StepTrial run_fixed_step(const Scene& scene, double dt, double duration, const BoundedCriterion& c,
                         double reference_peak, bool track_estimate) {
    Scene s = scene;
    IntegratorParams ip = s.integrator_params();
    ip.fixed_dt = dt;
    s.set_integrator_params(ip);
    s.set_track_energy(true);
    start_energy_budget(s);
    StepTrial t;
    t.dt = dt;
    const auto steps = static_cast<std::int64_t>(std::ceil(duration / dt));
    t.min_estimate = s.critical_time_step();
    for (std::int64_t k = 0; k < steps; ++k) {
        s.step();
        if (track_estimate && k % c.estimate_every == 0) {
            s.refresh_time_step(); // dt stays fixed: only the estimate is made anew
            t.min_estimate = std::min(t.min_estimate, s.critical_time_step());
        }
        // A blown-up run is seen early by its stress; the balance is checked at the end.
        if (k % 500 == 0) {
            const double p = mean_stress(s);
            if (!std::isfinite(p)) return t;
            t.peak_stress = std::max(t.peak_stress, p);
        }
    }
    const EnergyBudget b = energy_budget(s);
    t.energy_error = std::abs(b.relative_error);
    t.mean_stress = mean_stress(s);
    t.peak_stress = std::max(t.peak_stress, t.mean_stress);
    const bool stress_ok =
        !(reference_peak > 0) || t.peak_stress <= (1 + c.stress_tolerance) * reference_peak;
    t.bounded = std::isfinite(t.mean_stress) && t.energy_error <= c.energy_tolerance && stress_ok;
    return t;
}

void set_drained_probe(Scene& s, double axial_rate) {
    const double p = mean_stress(s);
    s.controller.enabled = true;
    s.controller.axes[0] = AxisControl::stress_on_axis(0, p);
    s.controller.axes[1] = AxisControl::stress_on_axis(1, p);
    s.controller.axes[2] = AxisControl::rate(axial_rate);
}

StepBisection bisect_stable_step(const Scene& scene, double low, double high,
                                 const BoundedCriterion& c, double rel_width) {
    StepBisection out;
    const double duration = static_cast<double>(c.steps) * high;
    out.reference = run_fixed_step(scene, low, duration, c, 0, true);
    out.trials = 1;
    out.history.push_back(out.reference);
    if (!out.reference.bounded) return out;
    const double p_ref = out.reference.peak_stress;
    out.bounded_dt = low;
    const StepTrial top = run_fixed_step(scene, high, duration, c, p_ref);
    ++out.trials;
    out.history.push_back(top);
    if (top.bounded) {
        out.bounded_dt = high;
        return out;
    }
    double hi = high;
    while (hi - out.bounded_dt > rel_width * out.bounded_dt) {
        const double mid = 0.5 * (out.bounded_dt + hi);
        const StepTrial t = run_fixed_step(scene, mid, duration, c, p_ref);
        ++out.trials;
        out.history.push_back(t);
        (t.bounded ? out.bounded_dt : hi) = mid;
    }
    out.unbounded_dt = hi;
    return out;
}

} // namespace vsl
