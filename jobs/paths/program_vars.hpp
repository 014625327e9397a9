#pragma once
// The checkpointed variables of a loading program (jobs/paths/program.cpp): the stage it runs
// and what that stage started from. The controls themselves are in the scene's controller.
#include "jobs/paths/program_spec.hpp"

#include <array>
#include <cstdint>

namespace vsl::jobs {

struct ProgramVars {
    std::int64_t stage = 0;       ///< the stage running (its index in the program)
    std::int64_t stage_step0 = 0; ///< the scene's step count when the stage began
    double stage_t0 = 0;          ///< s, the scene's time when the stage began
    /// The stop quantities (StopQuantity order, SI) at the stage's start.
    std::array<double, stop_quantities> start{};
    double direction = 0;         ///< cycles: +1 toward high, -1 toward low
    std::int64_t half_cycles = 0; ///< cycles (triangle): the reversals so far
    double record_dt = 0;         ///< s between the time-driven rows of a cycling stage
    double next_record_time = 0;  ///< s after the stage's start of the next such row
    /// The stage's largest |tau12 / s11| so far (signed) and gamma12 there: a simple shear's
    /// peak mobilised shear ratio (tau / sigma_v', x1 vertical).
    double tau12_ratio_peak = 0;
    double gamma12_at_peak = 0;

    bool operator==(const ProgramVars&) const = default;
};

/// The checkpoint's names of ProgramVars::start, in StopQuantity order.
inline constexpr const char* program_start_names[stop_quantities] = {
    "program_start_eps11",        "program_start_eps22",   "program_start_eps33",
    "program_start_gamma23",      "program_start_gamma13", "program_start_gamma12",
    "program_start_eps_v",        "program_start_s11",     "program_start_s22",
    "program_start_s33",          "program_start_s23",     "program_start_s13",
    "program_start_s12",          "program_start_p",       "program_start_q",
    "program_start_stress_ratio", "program_start_ru",      "program_start_ru_11"};

/// Calls f(name, field) for every field of v (job_state.hpp's for_each_var).
template <class Vars, class F>
void for_each_program_var(Vars& v, F&& f) {
    f("program_stage", v.stage);
    f("program_stage_step0", v.stage_step0);
    f("program_stage_t0", v.stage_t0);
    for (std::size_t k = 0; k < stop_quantities; ++k) f(program_start_names[k], v.start[k]);
    f("program_direction", v.direction);
    f("program_half_cycles", v.half_cycles);
    f("program_record_dt", v.record_dt);
    f("program_next_record_time", v.next_record_time);
    f("program_tau12_ratio_peak", v.tau12_ratio_peak);
    f("program_gamma12_at_peak", v.gamma12_at_peak);
}

} // namespace vsl::jobs
