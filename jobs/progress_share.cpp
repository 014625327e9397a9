#include "jobs/progress_share.hpp"

#include "jobs/paths/loading_path.hpp"

#include <algorithm>
#include <cmath>

namespace vsl::jobs {

namespace {

// The steps of generation steps 2 and 3 over those of step 1: step 2 ends when the pressure
// falls to p0 and step 3 at equilibrium, a few per cent of step 1 (loose samples at 2000 and
// 10 000 spheres: 96 % of the steps in step 1), the same split generation_progress uses.
constexpr double step1_share = 0.9;

// A cyclic quarter cycle takes the time the sample strains ramp_reference_strain at the
// reference rate (jobs/paths/cyclic.cpp): a cycle is four of them.
constexpr double strain_per_cycle = 4 * ramp_reference_strain;

// A drained test with its spin inertia derived (set_test_integrator) takes about 2.5 times
// fewer steps than with the spheres' own (docs/time_step.md).
constexpr double derived_spin_step_gain = 2.5;

} // namespace

std::optional<double> strain_budget(const TestSpec& t) {
    switch (t.kind) {
    case TestKind::drained:
    case TestKind::undrained:
    case TestKind::q_constant: // at most: its constant-q stage ends at the collapse
        return t.axial_strain_max;
    case TestKind::cyclic_undrained: // at most: it ends at liquefaction
        if (t.q_rate > 0) return std::nullopt;
        return strain_per_cycle * double(t.max_cycles);
    case TestKind::proportional: {
        double total = 0, at = 0;
        for (double target : t.strain_turning_points) {
            total += std::abs(target - at);
            at = target;
        }
        return total;
    }
    default:
        return std::nullopt;
    }
}

std::optional<double> test_steps_per_generation_step(const TestSpec& t, double n_start) {
    const GenerationSpec& g = t.sample.generate;
    const auto budget = strain_budget(t);
    if (!budget || t.numerics.strain_rate > 0 || g.numerics.strain_rate > 0) return std::nullopt;
    // Step 1 compresses each axis at the reference rate until n_t: (1 - n) grows as exp(3 eps).
    const double eps1 = std::log((1 - g.target_porosity) / (1 - n_start)) / 3;
    if (!(eps1 > 0)) return std::nullopt;
    const double p0 = t.p0.value_or(g.p0);
    const double generation = eps1 / step1_share / (g.numerics.inertial_number * std::sqrt(g.p0));
    double test = *budget / (t.numerics.inertial_number * std::sqrt(p0));
    if (t.kind == TestKind::drained && t.numerics.rotational_inertia_scale == 0)
        test /= derived_spin_step_gain;
    return test / generation;
}

double embedded_test_fraction(double generation_steps, double test_steps, double progress,
                              std::optional<double> steps_ratio, double fallback_share) {
    const double g = std::max(generation_steps, 1.0);
    const double prior = steps_ratio ? g * *steps_ratio : g * (1 / fallback_share - 1);
    double expected = prior;
    if (progress >= 0.02) {
        const double beta = std::clamp((progress - 0.02) / 0.08, 0.0, 1.0);
        expected = (1 - beta) * prior + beta * test_steps / progress;
    }
    return std::clamp((g + test_steps) / (g + std::max(expected, test_steps)), 0.0, 1.0);
}

} // namespace vsl::jobs
