#include "jobs/paths/program_spec.hpp"

#include "common/enum_names.hpp"

#include <cmath>

namespace vsl::jobs {

namespace {

constexpr double kPa = 1e3;
/// Stresses a program may name, kPa (either sign: shear stresses and extension).
constexpr double max_stress_kPa = 1e6;

const char* const control_keys[] = {"rate", "target_kPa", "ramp_kPa", "hold", "cycles", "free"};

bool is_normal(int component) {
    return component < 3;
}

/// A stress rate: 0 (derived from the loading rate, the default) or in [1e-6, 1e12] kPa/s.
double read_stress_rate(SpecReader& r) {
    const double x = r.number("stress_rate_kPa_s", 0, 0, 1e12);
    if (x != 0 && x < 1e-6) r.problem("stress_rate_kPa_s", "must be 0 (derived) or >= 1e-6 kPa/s");
    return x * kPa;
}

/// A flag that is there to be true ({"hold": true}).
void read_true(SpecReader& r, const char* key) {
    if (!r.boolean(key, true)) r.problem(key, "must be true (leave the field out otherwise)");
}

void read_cycles(SpecReader r, ComponentControl& c) {
    c.low = r.required_number("low_kPa", -max_stress_kPa, max_stress_kPa) * kPa;
    c.high = r.required_number("high_kPa", -max_stress_kPa, max_stress_kPa) * kPa;
    c.waveform = enum_from_name<Waveform>(r.choice("waveform", "triangle", {"triangle", "sine"}),
                                          waveform_names)
                     .value_or(Waveform::triangle);
    c.stress_rate = read_stress_rate(r);
    if (!(c.low < c.high)) r.problem("high_kPa", "must be above low_kPa");
    r.finish();
}

ComponentControl read_control(SpecReader r, int component, Drainage drainage) {
    ComponentControl c;
    int given = 0;
    for (const char* key : control_keys) given += r.has(key) ? 1 : 0;
    if (given != 1)
        r.problem("", "give exactly one of: rate (x the reference strain rate), target_kPa, "
                      "ramp_kPa, hold, cycles, free");
    if (r.has("rate")) {
        c.rate = r.number("rate", 0, -1e3, 1e3);
    } else if (r.has("target_kPa")) {
        c.mode = ControlMode::target;
        c.stress = r.number("target_kPa", 0, -max_stress_kPa, max_stress_kPa) * kPa;
    } else if (r.has("ramp_kPa")) {
        c.mode = ControlMode::ramp;
        c.stress = r.number("ramp_kPa", 0, -max_stress_kPa, max_stress_kPa) * kPa;
        c.stress_rate = read_stress_rate(r);
    } else if (r.has("hold")) {
        c.mode = ControlMode::hold;
        read_true(r, "hold");
    } else if (r.has("cycles")) {
        c.mode = ControlMode::cycles;
        read_cycles(r.object("cycles"), c);
    } else if (r.has("free")) {
        c.mode = ControlMode::free;
        read_true(r, "free");
        if (!is_normal(component))
            r.problem("free", "only a normal component (11, 22, 33) can be free");
        else if (drainage != Drainage::constant_volume)
            r.problem("free", "a free component needs a constant_volume stage");
    }
    if (r.has("gain")) {
        c.gain = r.number("gain", 0, 0, 1, true);
        if (!c.stress_controlled())
            r.problem("gain", "only a stress-controlled component has a servo gain");
    }
    r.finish();
    return c;
}

/// The range of a stop condition's value, in the units of its key.
struct StopRange {
    double lo, hi, scale;
};

StopRange stop_range(StopQuantity q) {
    if (q <= StopQuantity::eps_v) return {-1, 1, 1};
    if (q <= StopQuantity::q) return {-max_stress_kPa, max_stress_kPa, kPa};
    if (q == StopQuantity::stress_ratio) return {-10, 10, 1};
    return {-10, 1, 1}; // r_u
}

void read_stop(SpecReader r, Stage& s) {
    for (std::size_t q = 0; q < stop_quantities; ++q)
        for (std::size_t t = 0; t < stop_test_names.size(); ++t) {
            const auto quantity = static_cast<StopQuantity>(q);
            const auto test = static_cast<StopTest>(t);
            const std::string key = stop_key(quantity, test);
            const StopRange range = stop_range(quantity);
            if (test == StopTest::abs_above) {
                const double v = r.number(key, 0, 0, range.hi, true);
                if (r.has(key)) s.stop.push_back({quantity, test, v * range.scale});
            } else {
                const double v = r.number(key, 0, range.lo, range.hi);
                if (r.has(key)) s.stop.push_back({quantity, test, v * range.scale});
            }
        }
    s.max_cycles = r.integer("cycles", 0, 0, 1000000);
    s.max_steps = r.integer("steps", 0, 0, 100'000'000'000LL);
    if (s.max_cycles > 0 && s.cycling_component() < 0)
        r.problem("cycles", "needs a component of the stage that cycles");
    if (s.stop.empty() && s.max_cycles == 0 && s.max_steps == 0)
        r.problem("", "needs at least one condition: QUANTITY_above, QUANTITY_below or "
                      "QUANTITY_abs_above (QUANTITY one of eps11 ... gamma12, eps_v, s11_kPa ... "
                      "s12_kPa, p_kPa, q_kPa, stress_ratio, ru, ru_11), cycles or steps");
    r.finish();
}

Stage read_stage(SpecReader r, std::size_t index) {
    Stage s;
    s.name = r.optional_string("name", 200).value_or("stage " + std::to_string(index + 1));
    s.drainage =
        enum_from_name<Drainage>(r.choice("drainage", "drained", {"drained", "constant_volume"}),
                                 drainage_names)
            .value_or(Drainage::drained);
    if (!r.has("control"))
        r.problem("control", "is required: {\"11\": {...}, ...}, one entry per controlled "
                             "component");
    SpecReader control = r.object("control");
    int free = 0, cycling = 0;
    for (int k = 0; k < 6; ++k) {
        const std::string key(component_names[k]);
        if (control.has(key)) {
            s.control[k] = read_control(control.object(key), k, s.drainage);
        } else if (is_normal(k) && s.drainage == Drainage::constant_volume) {
            s.control[k].mode = ControlMode::free;
        } else if (is_normal(k)) {
            control.object(key); // described, for the schema
            control.problem(key, "is required in a drained stage: rate, target_kPa, ramp_kPa, "
                                 "hold or cycles");
        } else {
            control.object(key); // absent shear components hold their strain (rate 0)
        }
        free += s.control[k].mode == ControlMode::free ? 1 : 0;
        cycling += s.control[k].mode == ControlMode::cycles ? 1 : 0;
    }
    const auto held = [&](int k) {
        return s.control[k].mode == ControlMode::rate && s.control[k].rate == 0;
    };
    // Constant volume: a free normal strain keeps it, or all three are held (simple shear).
    if (s.drainage == Drainage::constant_volume && free == 0 && !(held(0) && held(1) && held(2)))
        control.problem("", "a constant_volume stage leaves at least one of 11, 22, 33 free "
                            "(absent, or {\"free\": true}) or holds all three ({\"rate\": 0})");
    if (cycling > 1) control.problem("", "at most one component of a stage cycles");
    control.finish();
    if (r.has("jaky_phi_deg")) s.jaky_phi_deg = r.number("jaky_phi_deg", 30, 0, 90, true, true);
    read_stop(r.object("stop"), s);
    if (!r.has("stop")) r.problem("stop", "is required: the conditions that end the stage");
    r.finish();
    return s;
}

nlohmann::json control_json(const ComponentControl& c) {
    nlohmann::json j;
    switch (c.mode) {
    case ControlMode::rate:
        j["rate"] = c.rate;
        break;
    case ControlMode::target:
        j["target_kPa"] = c.stress / kPa;
        break;
    case ControlMode::ramp:
        j["ramp_kPa"] = c.stress / kPa;
        j["stress_rate_kPa_s"] = c.stress_rate / kPa;
        break;
    case ControlMode::hold:
        j["hold"] = true;
        break;
    case ControlMode::cycles:
        j["cycles"] = {{"low_kPa", c.low / kPa},
                       {"high_kPa", c.high / kPa},
                       {"waveform", std::string(enum_name(c.waveform, waveform_names))},
                       {"stress_rate_kPa_s", c.stress_rate / kPa}};
        break;
    case ControlMode::free:
        j["free"] = true;
        break;
    }
    if (c.gain > 0) j["gain"] = c.gain;
    return j;
}

} // namespace

int Stage::cycling_component() const {
    for (int k = 0; k < 6; ++k)
        if (control[k].mode == ControlMode::cycles) return k;
    return -1;
}

std::string stop_key(StopQuantity q, StopTest t) {
    return std::string(enum_name(q, stop_quantity_names)) + "_" +
           std::string(enum_name(t, stop_test_names));
}

ProgramSpec read_program(SpecReader& r, std::optional<double> p0) {
    ProgramSpec p;
    if (r.has("stages") == r.has("preset"))
        r.problem("stages", "give exactly one of stages (a list of stages) and preset "
                            "(docs/programs.md)");
    auto stages = r.objects("stages", max_program_stages,
                            "the stages in order, each with its control per component and its "
                            "stop conditions (docs/programs.md)");
    if (r.has("preset")) p.stages = read_preset(r.object("preset"), p0);
    for (std::size_t k = 0; k < stages.size(); ++k) {
        p.stages.push_back(read_stage(stages[k], k));
        for (std::size_t i = 0; i < k; ++i)
            if (p.stages[i].name == p.stages[k].name)
                stages[k].problem("name", "must differ from stage " + std::to_string(i + 1) +
                                              "'s (the summary names each stage's end by it)");
    }
    return p;
}

nlohmann::json program_json(const ProgramSpec& p) {
    nlohmann::json stages = nlohmann::json::array();
    for (const Stage& s : p.stages) {
        nlohmann::json control = nlohmann::json::object();
        for (int k = 0; k < 6; ++k) {
            // A shear component at rate 0 is what its absence means: left out, as given.
            const ComponentControl& c = s.control[k];
            if (!is_normal(k) && c.mode == ControlMode::rate && c.rate == 0 && c.gain == 0)
                continue;
            control[std::string(component_names[k])] = control_json(c);
        }
        nlohmann::json stop = nlohmann::json::object();
        for (const StopCondition& c : s.stop)
            stop[stop_key(c.quantity, c.test)] = c.value / stop_range(c.quantity).scale;
        if (s.max_cycles > 0) stop["cycles"] = s.max_cycles;
        if (s.max_steps > 0) stop["steps"] = s.max_steps;
        nlohmann::json stage = {{"name", s.name},
                                {"drainage", std::string(enum_name(s.drainage, drainage_names))},
                                {"control", control},
                                {"stop", stop}};
        if (s.jaky_phi_deg > 0) stage["jaky_phi_deg"] = s.jaky_phi_deg;
        stages.push_back(std::move(stage));
    }
    return stages;
}

bool program_may_collapse(const ProgramSpec& p) {
    for (const Stage& s : p.stages)
        if (s.drainage == Drainage::constant_volume || s.cycling_component() >= 0) return true;
    return false;
}

} // namespace vsl::jobs
