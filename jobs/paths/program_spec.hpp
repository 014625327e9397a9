#pragma once
// The spec of a loading program (issue 39, docs/programs.md): stages run one after the other,
// each with a control for each of the cell's six components (11, 22, 33, 23, 13, 12: a strain
// rate or a stress), drained or at constant volume, until one of its stop conditions holds.
// Reading, validation and the canonical JSON of a program live here; its run in program.cpp.
#include "jobs/spec_reader.hpp"

#include <nlohmann/json.hpp>

#include <array>
#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace vsl::jobs {

/// The components in Voigt order: normal 11, 22, 33 (the controller's axes), then shear 23,
/// 13, 12 (CellController::shear).
inline constexpr std::array<std::string_view, 6> component_names{"11", "22", "33",
                                                                 "23", "13", "12"};

enum class ControlMode : std::uint8_t {
    rate,   ///< strain rate, a multiple of the job's reference strain rate
    target, ///< the stress servo holds a target
    ramp,   ///< the stress target moves linearly from the stage's start to a value, then holds
    hold,   ///< the stress servo holds the stress the component had at the stage's start
    cycles, ///< the stress target cycles between two values
    free,   ///< constant-volume stages only: the normal strain the volume constraint leaves
};
inline constexpr std::array<std::string_view, 6> control_mode_names{"rate", "target", "ramp",
                                                                    "hold", "cycles", "free"};

enum class Waveform : std::uint8_t { triangle, sine };
inline constexpr std::array<std::string_view, 2> waveform_names{"triangle", "sine"};

struct ComponentControl {
    ControlMode mode = ControlMode::rate;
    double rate = 0;          ///< x the reference strain rate (rate), compression-positive
    double stress = 0;        ///< Pa: the target (target, ramp)
    double stress_rate = 0;   ///< Pa/s, > 0 (ramp, cycles); 0: derived from the loading rate
    double low = 0, high = 0; ///< Pa, the bounds of the cycles (low < high)
    Waveform waveform = Waveform::triangle;
    double gain = 0; ///< the stress servo's gain; 0: the controller's (CellController::gain)

    bool stress_controlled() const {
        return mode != ControlMode::rate && mode != ControlMode::free;
    }
};

enum class Drainage : std::uint8_t { drained, constant_volume };
inline constexpr std::array<std::string_view, 2> drainage_names{"drained", "constant_volume"};

/// What a stop condition watches, as measured at the end of each chunk; strains from the
/// test's start, r_u from the stage's start.
enum class StopQuantity : std::uint8_t {
    eps11,
    eps22,
    eps33,
    gamma23,
    gamma13,
    gamma12,
    eps_v,
    s11,
    s22,
    s33,
    s23,
    s13,
    s12,
    p,
    q,
    stress_ratio, ///< q / p
    ru,           ///< 1 - p / p at the stage's start
    ru_11,        ///< 1 - s11 / s11 at the stage's start (simple shear: x1 vertical)
};
inline constexpr std::array<std::string_view, 18> stop_quantity_names{
    "eps11",   "eps22",   "eps33",   "gamma23",      "gamma13", "gamma12",
    "eps_v",   "s11_kPa", "s22_kPa", "s33_kPa",      "s23_kPa", "s13_kPa",
    "s12_kPa", "p_kPa",   "q_kPa",   "stress_ratio", "ru",      "ru_11"};
inline constexpr std::size_t stop_quantities = stop_quantity_names.size();

enum class StopTest : std::uint8_t { above, below, abs_above };
inline constexpr std::array<std::string_view, 3> stop_test_names{"above", "below", "abs_above"};

struct StopCondition {
    StopQuantity quantity = StopQuantity::eps11;
    StopTest test = StopTest::above;
    double value = 0; ///< SI (Pa for stresses)
};

struct Stage {
    std::string name;
    Drainage drainage = Drainage::drained;
    std::array<ComponentControl, 6> control{};
    std::vector<StopCondition> stop;
    long long max_cycles = 0; ///< stop after this many full cycles (0: no such condition)
    long long max_steps = 0;  ///< the stage's budget of steps (0: none); reached, the stage ends
    /// An oedometric stage's phi' (degrees) whose Jaky K0 = 1 - sin phi' its summary sets
    /// beside the measured K0; 0: none.
    double jaky_phi_deg = 0;

    /// The component that cycles, if any (at most one does).
    int cycling_component() const;
};

struct ProgramSpec {
    std::vector<Stage> stages;
};

inline constexpr std::size_t max_program_stages = 100;

/// The "stages" field of a program job (or its "preset"), every problem named by its path
/// ("stages[1].control.12.cycles.low_kPa") and its allowed range; p0 the test's, if given.
ProgramSpec read_program(SpecReader& r, std::optional<double> p0);
/// A preset's stages (program_presets.cpp): "preset": {"name": "k0" | "simple_shear" |
/// "cyclic_simple_shear", ...}.
std::vector<Stage> read_preset(SpecReader r, std::optional<double> p0);
/// The canonical JSON of the "stages" field.
nlohmann::json program_json(const ProgramSpec& p);
/// Whether a program can lose stability (a constant-volume stage, cycles): its spins are then
/// left unscaled, as in the undrained and cyclic tests (set_test_integrator).
bool program_may_collapse(const ProgramSpec& p);
/// The key of a stop condition in a stage's "stop" object ("eps11_above").
std::string stop_key(StopQuantity q, StopTest t);

} // namespace vsl::jobs
