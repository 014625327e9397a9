// The cyclic undrained path (section 6.3): isochoric, q servo-controlled between +q_cyc and
// -q_cyc, cycle after cycle until liquefaction (by p', by double-amplitude strain, or by a
// strain runaway) or the cycle cap.
#include "jobs/element_test.hpp"
#include "jobs/paths/loading_path.hpp"

#include <algorithm>
#include <cmath>

namespace vsl::jobs {

namespace {

// q = s1 - (s2 + s3) / 2, the combination the axial servo holds.
const Vec3 deviator(1, -0.5, -0.5);

class Cyclic final : public LoadingPath {
  public:
    void setup(ElementTest& t, double rate, double p0) override {
        // Isochoric, q servo-controlled between +q_cyc and -q_cyc (section 6.3).
        const TestSpec& spec = t.spec();
        CyclicVars& cv = t.vars().cyclic;
        auto& sm = t.summary();
        Scene& s = t.scene();
        const double q_cyc = spec.q_cyc_ratio > 0 ? spec.q_cyc_ratio * 2 * p0 : spec.q_cyc;
        cv.q_cyc = q_cyc;
        sm["q_cyc_kPa"] = q_cyc / kPa;
        sm["cyclic_stress_ratio"] = q_cyc / (2 * p0);
        const double q_rate = spec.q_rate > 0 ? spec.q_rate : q_cyc * rate / ramp_reference_strain;
        cv.q_rate = q_rate;
        cv.direction = 1;
        cv.half_cycles = 0;
        cv.eps1_min = 0;
        cv.eps1_max = 0;
        cv.da_first = 0;
        cv.eps1_reversal = 0;
        cv.p_min_cycle = p0;
        cv.du_max_cycle = 0;
        auto& ctl = s.controller;
        ctl.max_strain_rate = 50 * rate;
        ctl.axes[0] = AxisControl::combination(deviator, 0.0, q_rate, s.time);
        ctl.axes[1] = AxisControl::following(Vec3(-0.5, 0, 0));
        ctl.axes[2] = AxisControl::following(Vec3(-0.5, 0, 0));
        t.job().st.series.emplace_back("cycles", std::vector<std::string>{"cycle", "p_min_kPa",
                                                                          "p_end_kPa", "du_max_kPa",
                                                                          "eps1_min", "eps1_max"});
        cv.record_dt = q_cyc / q_rate / 25;
    }

    void chunk(ElementTest& t, const StatePoint& sp) override {
        const double du = t.vars().test.p0 - sp.sigma[2];
        follow_cycle(t, sp, du);
        Scene& s = t.scene();
        const CyclicVars& cv = t.vars().cyclic;
        t.vars().test.next_chunk_steps =
            steps_to_target(s.controller.axes[0], cv.direction * cv.q_cyc, s.time, s.dt());
        const double cycles = double(t.vars().cyclic.half_cycles) / 2;
        record(t, sp, du, cycles);
        check_end(t, sp, cycles);
    }

    void extremes(ElementTest&, const StatePoint&) override {}

  private:
    /// Steps of the next chunk: those that bring a ramping target to `end` (at least 1, at most
    /// a chunk), or a few while the target holds and q closes in on it.
    static std::int64_t steps_to_target(const AxisControl& axis, double end, double time,
                                        double dt) {
        constexpr std::int64_t hold_steps = 5;
        if (axis.target_rate == 0) return hold_steps;
        const double steps = std::ceil((end - axis.target_at(time)) / (axis.target_rate * dt));
        return static_cast<std::int64_t>(std::clamp(steps, 1.0, double(chunk_steps)));
    }

    /// The target q and its reversals; a row of the cycles series at the end of each cycle.
    static void follow_cycle(ElementTest& t, const StatePoint& sp, double du) {
        Scene& s = t.scene();
        CyclicVars& cv = t.vars().cyclic;
        auto& axis = s.controller.axes[0];
        // The target q ramps at q_rate toward +-q_cyc, then holds until q gets there. The
        // target moves within a chunk, so the chunk that would carry it past q_cyc is cut to
        // land on it, and a held target is watched every few steps: with whole chunks the
        // target ran past q_cyc and q reversed up to a chunk late, 18 % above the amplitude
        // asked for at I = 3e-3 (6 % at 1e-3), and N_liq followed the loading rate.
        const double dir = cv.direction, q_cyc = cv.q_cyc;
        const double target = axis.target_at(s.time);
        if (dir * target >= q_cyc)
            axis = AxisControl::combination(deviator, dir * q_cyc, 0.0, s.time);
        cv.eps1_min = std::min(cv.eps1_min, sp.eps[0]);
        cv.eps1_max = std::max(cv.eps1_max, sp.eps[0]);
        cv.p_min_cycle = std::min(cv.p_min_cycle, sp.p);
        cv.du_max_cycle = std::max(cv.du_max_cycle, du);
        if (!(dir * sp.q >= q_cyc * 0.999)) return;
        // Reversal.
        cv.direction = -dir;
        cv.half_cycles += 1;
        cv.eps1_reversal = sp.eps[0];
        axis = AxisControl::combination(deviator, sp.q, -dir * cv.q_rate, s.time);
        if (!(dir < 0)) return;
        // A full cycle (compression then extension) is complete.
        t.job().st.table("cycles").add({double(cv.half_cycles) / 2, cv.p_min_cycle / kPa,
                                        sp.p / kPa, cv.du_max_cycle / kPa, cv.eps1_min,
                                        cv.eps1_max});
        cv.p_min_cycle = sp.p;
        cv.du_max_cycle = du;
        cv.da_strain = cv.eps1_max - cv.eps1_min;
        if (cv.half_cycles == 2) cv.da_first = cv.da_strain;
        cv.eps1_min = sp.eps[0];
        cv.eps1_max = sp.eps[0];
    }

    /// Progress, rows at a fixed time interval, and the onsets once passed.
    static void record(ElementTest& t, const StatePoint& sp, double du, double cycles) {
        const TestSpec& spec = t.spec();
        ProtocolVars& v = t.vars();
        const CyclicVars& cv = v.cyclic;
        const double time = t.scene().time, p0 = v.test.p0;
        v.test.progress = std::max(cycles / double(spec.max_cycles), 1 - sp.p / p0);
        if (time - v.test.t0 >= v.cyclic.next_record_time) {
            v.cyclic.next_record_time = time - v.test.t0 + v.cyclic.record_dt;
            t.record_row();
        }
        auto& sm = t.summary();
        const auto state = [&] {
            return nlohmann::json{{"p_kPa", sp.p / kPa},
                                  {"du_kPa", du / kPa},
                                  {"q_kPa", sp.q / kPa},
                                  {"cycle", cycles},
                                  {"eps1", sp.eps[0]}};
        };
        // Two readings of the onset of instability: an absolute strain, and the end of the
        // quasi-elastic cycles, where a half cycle strains the sample ratio times as much as the
        // first cycle did (its secant stiffness 2 q_cyc / excursion below 1/ratio of the first
        // cycle's; ratio 2 is Hardin and Drnevich's reference strain, G/G0 = 1/2). The second
        // does not depend on how stiff the contacts make the sample.
        if (!sm.contains("instability") && std::abs(sp.eps[0]) > spec.instability_strain)
            sm["instability"] = state();
        if (!sm.contains("softening_onset") && cv.da_first > 0 &&
            std::abs(sp.eps[0] - cv.eps1_reversal) > spec.softening_ratio * cv.da_first) {
            sm["softening_onset"] = state();
            sm["softening_onset"]["first_cycle_da"] = cv.da_first;
        }
    }

    /// Liquefaction by p', by the double-amplitude strain or by a runaway; or the cycle cap.
    static void check_end(ElementTest& t, const StatePoint& sp, double cycles) {
        const TestSpec& spec = t.spec();
        const CyclicVars& cv = t.vars().cyclic;
        auto& sm = t.summary();
        const double da = std::max(cv.da_strain, cv.eps1_max - cv.eps1_min);
        const bool by_p = sp.p < spec.liquefaction_p_ratio * t.vars().test.p0;
        const bool by_da =
            spec.liquefaction_double_amplitude > 0 && da >= spec.liquefaction_double_amplitude;
        const bool runaway = std::abs(sp.eps[0]) > 0.3;
        if (by_p || by_da || runaway) {
            t.record_row();
            sm["liquefied"] = true;
            sm["liquefaction_criterion"] =
                by_p ? "p_ratio" : (by_da ? "double_amplitude" : "strain_runaway");
            sm["N_liq"] = cycles;
            t.finish();
        } else if (cycles >= double(spec.max_cycles)) {
            sm["liquefied"] = false;
            sm["N_liq"] = nullptr; // "no liquefaction", not N = cap
            sm["cycles_run"] = cycles;
            t.finish();
        }
    }
};

} // namespace

std::unique_ptr<LoadingPath> make_cyclic_path() {
    return std::make_unique<Cyclic>();
}

} // namespace vsl::jobs
