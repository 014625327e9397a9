// A loading program (issue 39, docs/programs.md): its stages one after the other, each setting
// the controller's six components (engine/controller.hpp) at its start, moving their targets
// (ramps, cycles) after each chunk, and ending at the first of its stop conditions.
#include "jobs/element_test.hpp"
#include "jobs/paths/loading_path.hpp"

#include "common/enum_names.hpp"

#include <algorithm>
#include <cmath>

namespace vsl::jobs {

namespace {

using Quantities = std::array<double, stop_quantities>;

/// The stop quantities at sp (SI); r_u against the stage's start values `start`.
Quantities quantities(const StatePoint& sp, const Quantities& start) {
    Quantities x{};
    for (int k = 0; k < 3; ++k) {
        x[k] = sp.eps[k];
        x[3 + k] = sp.gamma[k];
        x[7 + k] = sp.sigma[k];
        x[10 + k] = sp.tau[k];
    }
    x[std::size_t(StopQuantity::eps_v)] = sp.eps_v;
    x[std::size_t(StopQuantity::p)] = sp.p;
    x[std::size_t(StopQuantity::q)] = sp.q;
    x[std::size_t(StopQuantity::stress_ratio)] = sp.p != 0 ? sp.q / sp.p : 0.0;
    const double p0 = start[std::size_t(StopQuantity::p)];
    const double s0 = start[std::size_t(StopQuantity::s11)];
    x[std::size_t(StopQuantity::ru)] = p0 != 0 ? 1 - sp.p / p0 : 0.0;
    x[std::size_t(StopQuantity::ru_11)] = s0 != 0 ? 1 - sp.sigma[0] / s0 : 0.0;
    return x;
}

/// Component k's stress at sp: a normal stress (11, 22, 33) or a shear stress (23, 13, 12).
double component_stress(const StatePoint& sp, int k) {
    return k < 3 ? sp.sigma[k] : sp.tau[k - 3];
}

/// Whether condition c holds for the quantities x.
bool met(const StopCondition& c, const Quantities& x) {
    const double v = x[std::size_t(c.quantity)];
    switch (c.test) {
    case StopTest::above:
        return v >= c.value;
    case StopTest::below:
        return v <= c.value;
    case StopTest::abs_above:
        return std::abs(v) >= c.value;
    }
    return false;
}

/// How far toward condition c the stage has come from its start values: 0 at the start, 1 at
/// the condition, above 1 past it (the rows' measure runs on past the end, as the fixed kinds').
double fraction(const StopCondition& c, const Quantities& x, const Quantities& start) {
    const double v = x[std::size_t(c.quantity)], v0 = start[std::size_t(c.quantity)];
    const double f = c.test == StopTest::abs_above ? std::abs(v) / c.value
                     : c.value != v0               ? (v - v0) / (c.value - v0)
                                                   : 1.0;
    return std::max(f, 0.0);
}

/// The stress targets a stage's component moves along (ramp, cycles): one place that says
/// where the target of component k is and sets it, whichever part of the controller holds it.
struct Target {
    double value, rate, time;
};

Target target_of(const CellController& ctl, int k) {
    if (k < 3) return {ctl.axes[k].target, ctl.axes[k].target_rate, ctl.axes[k].target_time};
    const ShearControl& c = ctl.shear[k - 3];
    return {c.target, c.target_rate, c.target_time};
}

/// A stress target for component k from `time` on, keeping the component's servo gains and,
/// for a target that only moves on (a ramp's hold, a reversal), its integral term.
void set_target(CellController& ctl, int k, Target t, bool keep_integral) {
    if (k < 3) {
        AxisControl& a = ctl.axes[k];
        const double integral = a.integral;
        a = AxisControl::stress_on_axis(k, t.value, t.rate, t.time);
        if (keep_integral) a.integral = integral;
        return;
    }
    ShearControl& c = ctl.shear[k - 3];
    const ShearControl old = c;
    c = ShearControl::stress(t.value, t.rate, t.time);
    c.gain = old.gain;
    c.integral_gain = old.integral_gain;
    if (keep_integral) c.integral = old.integral;
}

/// An oedometric (K0) stage: the vertical strain driven, no lateral strain, no shear.
bool oedometric(const Stage& st) {
    const auto held = [&](int k) {
        return st.control[k].mode == ControlMode::rate && st.control[k].rate == 0;
    };
    return st.control[0].mode == ControlMode::rate && st.control[0].rate != 0 && held(1) &&
           held(2) && held(3) && held(4) && held(5);
}

class Program final : public LoadingPath {
  public:
    void setup(ElementTest& t, double, double) override {
        t.vars().program = ProgramVars{};
        t.summary()["stages"] = nlohmann::json::object();
        start_stage(t, t.state_point());
    }

    void chunk(ElementTest& t, const StatePoint& sp) override {
        ProgramVars& v = t.vars().program;
        const Stage& st = stage(t);
        const Quantities x = quantities(sp, v.start);
        move_targets(t, sp);
        if (sp.sigma[0] != 0 && std::abs(sp.tau[2] / sp.sigma[0]) > std::abs(v.tau12_ratio_peak)) {
            v.tau12_ratio_peak = sp.tau[2] / sp.sigma[0];
            v.gamma12_at_peak = sp.gamma[2];
        }
        const std::int64_t steps = t.scene().step_count - v.stage_step0;
        double f = 0;
        for (const StopCondition& c : st.stop) f = std::max(f, fraction(c, x, v.start));
        if (st.max_cycles > 0)
            f = std::max(f, std::min(1.0, stage_cycles(t) / double(st.max_cycles)));
        if (st.max_steps > 0) f = std::max(f, std::min(1.0, double(steps) / double(st.max_steps)));
        const double n = double(t.spec().program.stages.size());
        t.vars().test.progress = (double(v.stage) + std::min(f, 1.0)) / n;
        bool recorded = false;
        if (t.record_due(double(v.stage) + f, n) || time_row_due(t)) {
            t.record_row();
            recorded = true;
        }
        const std::string ended = ended_by(t, st, x, steps);
        if (ended.empty()) return;
        // By name, not in a list: the regression tool compares objects' leaves, not arrays.
        t.summary()["stages"][st.name] = stage_summary(t, st, sp, ended, steps);
        // The last stage stays the current one: finish() records the last row (as the fixed
        // kinds' paths end), whose cycle and stress errors are that stage's.
        if (std::size_t(v.stage) + 1 == t.spec().program.stages.size()) return t.finish();
        if (!recorded) t.record_row(); // the turning point between two stages
        ++v.stage;
        start_stage(t, sp);
    }

    void extremes(ElementTest& t, const StatePoint& sp) override {
        const Stage& st = stage(t);
        const CellController& ctl = t.scene().controller;
        for (int k = 0; k < 6; ++k) {
            const ControlMode m = st.control[k].mode;
            if (m != ControlMode::target && m != ControlMode::hold) continue;
            const double target = target_of(ctl, k).value;
            worst(t.vars().errors.max_stress_error,
                  std::abs(component_stress(sp, k) - target) / t.vars().test.p0);
        }
    }

    double cycles(ElementTest& t) const override { return stage_cycles(t); }

  private:
    static const Stage& stage(ElementTest& t) {
        return t.spec().program.stages[std::size_t(t.vars().program.stage)];
    }

    /// The full cycles of the stage's cycling component so far (0 without one).
    static double stage_cycles(ElementTest& t) {
        const ProgramVars& v = t.vars().program;
        const Stage& st = stage(t);
        const int k = st.cycling_component();
        if (k < 0) return 0;
        if (st.control[k].waveform == Waveform::sine)
            return (t.scene().time - v.stage_t0) / period(st.control[k], t);
        return double(v.half_cycles) / 2;
    }

    /// The stress rate of a ramp or of cycles: given, or derived from the loading rate as the
    /// cyclic path's (the amplitude, or p0 for a ramp, in the time 0.2 % of strain takes).
    static double stress_rate(const ComponentControl& c, ElementTest& t) {
        if (c.stress_rate > 0) return c.stress_rate;
        const double scale =
            c.mode == ControlMode::cycles ? 0.5 * (c.high - c.low) : t.vars().test.p0;
        return scale * t.vars().rate / ramp_reference_strain;
    }

    /// A sine's period: the triangle's at the same stress rate (4 amplitudes a cycle).
    static double period(const ComponentControl& c, ElementTest& t) {
        return 2 * (c.high - c.low) / stress_rate(c, t);
    }

    static void start_stage(ElementTest& t, const StatePoint& sp) {
        ProgramVars& v = t.vars().program;
        Scene& s = t.scene();
        const Stage& st = stage(t);
        v = ProgramVars{.stage = v.stage}; // every other variable is the stage's own
        v.stage_step0 = s.step_count;
        v.stage_t0 = s.time;
        Quantities none{};
        v.start = quantities(sp, none);
        v.start[std::size_t(StopQuantity::ru)] = 0;
        v.start[std::size_t(StopQuantity::ru_11)] = 0;
        v.direction = 1;
        const double rate = t.vars().rate;
        auto& ctl = s.controller;
        const bool moves = std::any_of(st.control.begin(), st.control.end(), [](const auto& c) {
            return c.mode == ControlMode::ramp || c.mode == ControlMode::cycles;
        });
        // As the cyclic path: a stress that moves needs more headroom than a held one.
        ctl.max_strain_rate = (moves ? 50 : 10) * rate;
        Vec3 follow = Vec3::Zero();
        int free = 0;
        for (int a = 0; a < 3; ++a) free += st.control[a].mode == ControlMode::free ? 1 : 0;
        // Constant volume: the free normal strains share the others' volume change equally
        // (undrained triaxial: eps2 = eps3 = -eps1 / 2, section 6.1).
        for (int a = 0; a < 3 && free > 0; ++a)
            if (st.control[a].mode != ControlMode::free) follow[a] = -1.0 / free;
        for (int k = 0; k < 6; ++k)
            set_control(t, k, st.control[k], component_stress(sp, k), follow);
        const int c = st.cycling_component();
        if (c >= 0) {
            const ComponentControl& cc = st.control[c];
            v.direction = component_stress(sp, c) >= cc.high ? -1 : 1;
            v.record_dt = cc.waveform == Waveform::sine
                              ? period(cc, t) / 50
                              : (cc.high - cc.low) / stress_rate(cc, t) / 25;
        }
        move_targets(t, sp);
    }

    /// Component k's control at a stage's start, its stress then `now`.
    static void set_control(ElementTest& t, int k, const ComponentControl& c, double now,
                            const Vec3& follow) {
        auto& ctl = t.scene().controller;
        const double time = t.scene().time, rate = t.vars().rate;
        if (k >= 3) {
            // The shear components join in at the first stage that moves one, and stay on:
            // a later stage's rate 0 then holds the shear strain it reached.
            if (c.mode != ControlMode::rate || c.rate != 0) ctl.drive_shear = true;
            ShearControl& sc = ctl.shear[k - 3];
            sc = ShearControl::rate(c.rate * rate);
            sc.gain = c.gain > 0 ? c.gain : ctl.gain;
            sc.integral_gain = ctl.integral_gain;
        } else {
            ctl.axis_gain[k] = c.gain;
            ctl.axes[k] = c.mode == ControlMode::free ? AxisControl::following(follow)
                                                      : AxisControl::rate(c.rate * rate);
        }
        switch (c.mode) {
        case ControlMode::rate:
        case ControlMode::free:
            return;
        case ControlMode::target:
            return set_target(ctl, k, {c.stress, 0, time}, false);
        case ControlMode::hold:
            return set_target(ctl, k, {now, 0, time}, false);
        case ControlMode::ramp: {
            const double r = stress_rate(c, t);
            return set_target(ctl, k, {now, c.stress >= now ? r : -r, time}, false);
        }
        case ControlMode::cycles: {
            const double r = stress_rate(c, t);
            return set_target(ctl, k, {now, now >= c.high ? -r : r, time}, false);
        }
        }
    }

    /// After a chunk: ramps that reached their value hold it; the cycling component's target
    /// reverses (triangle) or follows its sine; the next chunk lands on a turning target.
    static void move_targets(ElementTest& t, const StatePoint& sp) {
        const Stage& st = stage(t);
        Scene& s = t.scene();
        auto& ctl = s.controller;
        std::int64_t steps = chunk_steps;
        const auto land = [&](double gap, double r) {
            steps = std::min(steps, std::int64_t(std::clamp(std::ceil(gap / (r * s.dt())), 1.0,
                                                            double(chunk_steps))));
        };
        for (int k = 0; k < 6; ++k) {
            const ComponentControl& c = st.control[k];
            const Target now = target_of(ctl, k);
            const double at = now.value + now.rate * (s.time - now.time);
            if (c.mode == ControlMode::ramp && now.rate != 0) {
                if ((at - c.stress) * now.rate >= 0)
                    set_target(ctl, k, {c.stress, 0, s.time}, true);
                else
                    land(std::abs(c.stress - at), std::abs(now.rate));
            } else if (c.mode == ControlMode::cycles && c.waveform == Waveform::sine) {
                follow_sine(t, k, c);
            } else if (c.mode == ControlMode::cycles) {
                follow_triangle(t, k, c, component_stress(sp, k), at, now);
                const Target next = target_of(ctl, k);
                const double bound = t.vars().program.direction > 0 ? c.high : c.low;
                if (next.rate != 0)
                    land(std::abs(bound - at), std::abs(next.rate));
                else
                    steps = std::min<std::int64_t>(steps, 5); // a held target: watched closely
            }
        }
        if (steps < chunk_steps) t.vars().test.next_chunk_steps = steps;
    }

    /// The cyclic path's triangle (cyclic.cpp): the target ramps toward the bound, holds there
    /// until the stress reaches it, then turns.
    static void follow_triangle(ElementTest& t, int k, const ComponentControl& c, double stress,
                                double at, const Target& now) {
        ProgramVars& v = t.vars().program;
        auto& ctl = t.scene().controller;
        const double time = t.scene().time, dir = v.direction;
        const double bound = dir > 0 ? c.high : c.low, amplitude = 0.5 * (c.high - c.low);
        if (now.rate != 0 && dir * (at - bound) >= 0) set_target(ctl, k, {bound, 0, time}, true);
        if (!(dir * (stress - bound) >= -0.001 * amplitude)) return;
        v.direction = -dir;
        v.half_cycles += 1;
        set_target(ctl, k, {stress, -dir * stress_rate(c, t), time}, true);
    }

    static void follow_sine(ElementTest& t, int k, const ComponentControl& c) {
        const double time = t.scene().time, tau = time - t.vars().program.stage_t0;
        const double mid = 0.5 * (c.high + c.low), amplitude = 0.5 * (c.high - c.low);
        const double w = 2 * pi / period(c, t);
        set_target(t.scene().controller, k,
                   {mid + amplitude * std::sin(w * tau), amplitude * w * std::cos(w * tau), time},
                   true);
    }

    static bool time_row_due(ElementTest& t) {
        ProgramVars& v = t.vars().program;
        if (v.record_dt <= 0) return false;
        const double elapsed = t.scene().time - v.stage_t0;
        if (elapsed < v.next_record_time) return false;
        v.next_record_time = elapsed + v.record_dt;
        return true;
    }

    /// The stop condition that holds (its key), or "".
    static std::string ended_by(ElementTest& t, const Stage& st, const Quantities& x,
                                std::int64_t steps) {
        for (const StopCondition& c : st.stop)
            if (met(c, x)) return stop_key(c.quantity, c.test);
        if (st.max_cycles > 0 && stage_cycles(t) >= double(st.max_cycles)) return "cycles";
        if (st.max_steps > 0 && steps >= st.max_steps) return "steps";
        return "";
    }

    static nlohmann::json stage_summary(ElementTest& t, const Stage& st, const StatePoint& sp,
                                        const std::string& ended, std::int64_t steps) {
        nlohmann::json j = {{"index", t.vars().program.stage},
                            {"ended_by", ended},
                            {"steps", steps},
                            {"time_s", t.scene().time - t.vars().program.stage_t0},
                            {"p_kPa", sp.p / kPa},
                            {"q_kPa", sp.q / kPa},
                            {"e", sp.e}};
        for (int k = 0; k < 3; ++k) {
            const std::string n(component_names[k]), m(component_names[3 + k]);
            j["s" + n + "_kPa"] = sp.sigma[k] / kPa;
            j["s" + m + "_kPa"] = sp.tau[k] / kPa;
            j["eps" + n] = sp.eps[k];
            j["gamma" + m] = sp.gamma[k];
        }
        // The lateral stress ratios (K0 of an oedometric stage: s22 / s11, x1 vertical) and
        // the mobilised shear ratio of a simple shear (tau / sigma_v').
        if (sp.sigma[0] != 0) {
            j["K_22"] = sp.sigma[1] / sp.sigma[0];
            j["K_33"] = sp.sigma[2] / sp.sigma[0];
            j["tau12_over_s11"] = sp.tau[2] / sp.sigma[0];
        }
        // A shear stage's peak ratio; its end value above is the critical state's reading
        // once the shear has run far enough (the simple_shear preset's 10 %).
        if (st.control[5].mode != ControlMode::rate || st.control[5].rate != 0) {
            j["tau12_over_s11_peak"] = t.vars().program.tau12_ratio_peak;
            j["gamma12_at_peak"] = t.vars().program.gamma12_at_peak;
        }
        if (oedometric(st) && sp.sigma[0] > 0) {
            // K0 = sigma_h' / sigma_v' and the friction angle Jaky's K0 = 1 - sin phi' gives
            // it, to set beside the phi' of a drained test on the same sample.
            const double k0 = 0.5 * (sp.sigma[1] + sp.sigma[2]) / sp.sigma[0];
            j["K0"] = k0;
            if (k0 >= 0 && k0 <= 1) j["phi_jaky_deg"] = std::asin(1 - k0) * 180 / pi;
            if (st.jaky_phi_deg > 0) {
                const double jaky = 1 - std::sin(st.jaky_phi_deg * pi / 180);
                j["K0_jaky"] = jaky;
                j["K0_over_jaky"] = k0 / jaky;
            }
        }
        const int c = st.cycling_component();
        if (c >= 0) {
            j["cycles"] = stage_cycles(t);
            // CSR = tau_cyc / sigma_v0' (x1 vertical) for a shear component's cycles, and
            // N_liq where a liquefaction criterion (r_u or a shear strain amplitude) ended them.
            const ComponentControl& cc = st.control[std::size_t(c)];
            const double sv0 = t.vars().program.start[std::size_t(StopQuantity::s11)];
            if (c >= 3 && sv0 > 0) j["CSR"] = 0.5 * (cc.high - cc.low) / sv0;
            const bool liquefied =
                ended.rfind("ru", 0) == 0 || ended.find("_abs_above") != std::string::npos;
            j["N_liq"] = liquefied ? nlohmann::json(stage_cycles(t)) : nlohmann::json(nullptr);
        }
        const Quantities x = quantities(sp, t.vars().program.start);
        j["ru"] = x[std::size_t(StopQuantity::ru)];
        j["ru_11"] = x[std::size_t(StopQuantity::ru_11)];
        return j;
    }
};

} // namespace

std::unique_ptr<LoadingPath> make_program_path() {
    return std::make_unique<Program>();
}

} // namespace vsl::jobs
