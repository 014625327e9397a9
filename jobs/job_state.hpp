#pragma once
// The resumable state of a running job: the engine scene, the protocol's phase and typed
// variables, the series recorded so far and the summary. A job advances chunk by chunk; between
// chunks the whole state can be saved, and a restored job continues bit-identically.
#include "engine/scene.hpp"
#include "jobs/job_types.hpp"
#include "jobs/paths/program_vars.hpp"

#include <cstdint>
#include <memory>
#include <optional>
#include <string>

namespace vsl::jobs {

/// Steps of the engine between two looks at the job (checks, rows, checkpoints).
constexpr int chunk_steps = 50;

// The variables' defaults are what the string-keyed map of format-1 checkpoints read for a key
// it did not hold, so that such a checkpoint loads into the same state (load_job_state).

/// References of the energy watch (runner.cpp): the budget at the last check, every
/// energy_window chunks.
struct EnergyWatchVars {
    std::int64_t chunks = 0;           ///< chunks since the stage's budget started
    double kinetic_ref = 0;            ///< J, kinetic energy at the last check
    double work_ref = 0;               ///< J, boundary work at the last check
    std::optional<double> elastic_ref; ///< J, contact energy at the last check

    bool operator==(const EnergyWatchVars&) const = default;
};

/// The three-step generation of section 4.1.
struct GenerationVars {
    double n_start = 1;     ///< porosity of the cloud, the start of step 1's progress
    double t2_start = 0;    ///< s, when step 2 began reducing the adhesion
    double t2_duration = 1; ///< s, the time over which step 2 takes the adhesion to 0
    double p_target = 0;    ///< Pa, step 3's isotropic stress
    /// Step 3's last allowed step count; set while step 3 runs.
    std::optional<std::int64_t> consolidation_budget;

    bool operator==(const GenerationVars&) const = default;
};

/// What every element test keeps, whatever its loading path.
struct TestVars {
    std::optional<double> sample_p0;       ///< Pa, the pressure the sample was consolidated to
    double p0 = 0;                         ///< Pa, the test's initial isotropic stress
    std::int64_t consolidation_budget = 0; ///< last allowed step of the consolidation to p0
    double t0 = 0;                         ///< s, scene time at the start of the loading
    double n_test0 = 0;                    ///< porosity at the start of the loading
    double v0 = 1;                         ///< m^3, cell volume at the first row
    double next_record = 0;                ///< progress measure of the next row (record_due)
    double progress = 0;                   ///< 0..1 along the loading path
    /// The next chunk's steps where a path shortens it to land on a target (q-constant).
    std::optional<std::int64_t> next_chunk_steps;
    std::int64_t last_chunk_steps = chunk_steps; ///< steps of the chunk just run
    /// The scene's step count when the sample was in place: the test's own steps (its
    /// consolidation and loading) count from here, not its sample's generation.
    std::int64_t step0 = 0;
    /// The next of the test's snapshots over its loading (ElementTest::record_row); a
    /// checkpoint written before it existed resumes at 0, which takes the next one due.
    std::int64_t next_snapshot = 0;

    bool operator==(const TestVars&) const = default;
};

/// The q-constant path (Eq. 18).
struct QConstantVars {
    std::optional<double> q_prev;  ///< Pa, q after the previous chunk (first stage)
    double c = 0;                  ///< Pa/s, the rate of Eq. 18 at which all stresses decrease
    double eps1_b = 0, time_b = 0; ///< axial strain and time where the constant-q stage began
    double epsv_min = 0;           ///< the dilation peak so far (smallest eps_v)
    std::optional<double> eps1_prev, time_prev; ///< the previous chunk's, for the strain rate
    std::optional<double> eps1_row;             ///< eps1 of the constant-q stage's last row

    bool operator==(const QConstantVars&) const = default;
};

/// The cyclic undrained path (section 6.3).
struct CyclicVars {
    double q_cyc = 0;     ///< Pa, the amplitude
    double q_rate = 0;    ///< Pa/s, the ramp of the target q
    double direction = 0; ///< +1 toward +q_cyc (compression), -1 toward -q_cyc; set up at 1
    std::int64_t half_cycles = 0;
    double eps1_min = 0, eps1_max = 0; ///< axial strain range of the current cycle
    double p_min_cycle = 0;            ///< Pa, the smallest p' of the current cycle
    double du_max_cycle = 0;           ///< Pa, the largest excess pore pressure of the cycle
    double da_strain = 0;              ///< double-amplitude axial strain of the last cycle
    double da_first = 0;               ///< double-amplitude axial strain of the first cycle
    double eps1_reversal = 0;          ///< axial strain at the last reversal of q
    double record_dt = 0;              ///< s between rows
    double next_record_time = 0;       ///< s after t0 of the next row

    bool operator==(const CyclicVars&) const = default;
};

/// The strain-driven proportional path (Eqs. 13-15).
struct ProportionalVars {
    std::int64_t turn = 0; ///< index of the turning point eps1 is heading to

    bool operator==(const ProportionalVars&) const = default;
};

/// The circular path (Eqs. 16-17).
struct CircularVars {
    double i2_rate = 0;   ///< Pa/s, I2's ramp during the preliminary compression
    double lode_rate = 0; ///< degrees/s along the circle
    double i2_now = 0;    ///< Pa, the current I2 target
    double lode_now = 0;  ///< degrees, the current Lode angle target

    bool operator==(const CircularVars&) const = default;
};

/// Accuracy of the constraints over the whole test; each is reported once measured.
struct ConstraintErrors {
    std::optional<double> max_volume_change, max_lateral_stress_error, max_p_error, max_b_error,
        max_i2_error;
    /// A program's: the largest error of a held stress target, relative to p0.
    std::optional<double> max_stress_error;

    bool operator==(const ConstraintErrors&) const = default;
};

/// Every variable of a job's protocol, by name: what the checkpoint saves besides the scene.
struct ProtocolVars {
    double rate = 0; ///< 1/s, the reference strain rate of the current stage
    EnergyWatchVars energy;
    GenerationVars generation;
    TestVars test;
    QConstantVars q_constant;
    CyclicVars cyclic;
    ProportionalVars proportional;
    CircularVars circular;
    ProgramVars program;
    ConstraintErrors errors;

    bool operator==(const ProtocolVars&) const = default;
};

/// Calls f(name, field) for every field of v, with the name the checkpoint stores it under (the
/// key of the old string-keyed checkpoints, so that those load into the same fields).
template <class Vars, class F>
void for_each_var(Vars& v, F&& f) {
    f("rate", v.rate);
    f("energy_chunks", v.energy.chunks);
    f("ke_ref", v.energy.kinetic_ref);
    f("work_ref", v.energy.work_ref);
    f("elastic_ref", v.energy.elastic_ref);
    f("n_start", v.generation.n_start);
    f("t2_start", v.generation.t2_start);
    f("t2_duration", v.generation.t2_duration);
    f("p_target", v.generation.p_target);
    f("step3_budget", v.generation.consolidation_budget);
    f("sample_p0", v.test.sample_p0);
    f("p0", v.test.p0);
    f("consolidate_budget", v.test.consolidation_budget);
    f("t0", v.test.t0);
    f("n_test0", v.test.n_test0);
    f("v0", v.test.v0);
    f("next_record", v.test.next_record);
    f("progress", v.test.progress);
    f("next_chunk_steps", v.test.next_chunk_steps);
    f("last_chunk_steps", v.test.last_chunk_steps);
    f("test_step0", v.test.step0);
    f("next_snapshot", v.test.next_snapshot);
    f("q_prev", v.q_constant.q_prev);
    f("c", v.q_constant.c);
    f("eps1_b", v.q_constant.eps1_b);
    f("time_b", v.q_constant.time_b);
    f("epsv_min", v.q_constant.epsv_min);
    f("eps1_prev", v.q_constant.eps1_prev);
    f("time_prev", v.q_constant.time_prev);
    f("eps1_row", v.q_constant.eps1_row);
    f("q_cyc", v.cyclic.q_cyc);
    f("q_rate", v.cyclic.q_rate);
    f("direction", v.cyclic.direction);
    f("half_cycles", v.cyclic.half_cycles);
    f("eps1_min", v.cyclic.eps1_min);
    f("eps1_max", v.cyclic.eps1_max);
    f("p_min_cycle", v.cyclic.p_min_cycle);
    f("du_max_cycle", v.cyclic.du_max_cycle);
    f("da_strain", v.cyclic.da_strain);
    f("da_first", v.cyclic.da_first);
    f("eps1_reversal", v.cyclic.eps1_reversal);
    f("record_dt", v.cyclic.record_dt);
    f("next_record_time", v.cyclic.next_record_time);
    f("turn", v.proportional.turn);
    f("i2_rate", v.circular.i2_rate);
    f("lode_rate", v.circular.lode_rate);
    f("i2_now", v.circular.i2_now);
    f("lode_now", v.circular.lode_now);
    f("max_volume_change", v.errors.max_volume_change);
    f("max_lateral_stress_error", v.errors.max_lateral_stress_error);
    f("max_p_error", v.errors.max_p_error);
    f("max_b_error", v.errors.max_b_error);
    f("max_i2_error", v.errors.max_i2_error);
    f("max_stress_error", v.errors.max_stress_error);
    for_each_program_var(v.program, f);
}

struct JobState {
    int phase = 0;
    ProtocolVars vars;
    std::vector<Series> series;
    nlohmann::json summary = nlohmann::json::object();
    std::unique_ptr<Scene> scene;
    std::optional<SampleOutput> sample;

    Series& table(const std::string& name);
};

/// The checkpoint of a job (format 2: typed variables).
std::string save_job_state(const JobState& s);
/// Loads format 2, or format 1 (variables as a name -> double map, before the typed variables):
/// each name goes to its field, once, here; an unknown name or a fractional count throws.
JobState load_job_state(const std::string& bytes);

} // namespace vsl::jobs
