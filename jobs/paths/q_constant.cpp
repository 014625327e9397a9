// The q-constant path (Eq. 18, Fig. 12): a drained compression up to q = q_target, then all three
// stresses decreasing at the same rate c < 0 with q held, until the sample collapses.
#include "jobs/element_test.hpp"
#include "jobs/paths/loading_path.hpp"

#include <cmath>

namespace vsl::jobs {

namespace {

void store_peak(ElementTest& t, const StatePoint& sp) {
    t.summary()["dilation_peak"] = {
        {"p_kPa", sp.p / kPa}, {"q_kPa", sp.q / kPa}, {"eps1", sp.eps[0]}, {"eps_v", sp.eps_v}};
}

class QConstant final : public LoadingPath {
  public:
    void setup(ElementTest& t, double rate, double p0) override {
        start_drained_compression(t, rate, p0);
    }

    void chunk(ElementTest& t, const StatePoint& sp) override {
        if (t.phase() == test_main)
            compress(t, sp);
        else
            hold_q(t, sp);
    }

    void extremes(ElementTest& t, const StatePoint& sp) override {
        if (t.phase() == test_main) track_lateral_stress(t, sp);
    }

  private:
    /// Drained compression up to q = q_target, then the stresses of Eq. 18.
    static void compress(ElementTest& t, const StatePoint& sp) {
        const TestSpec& spec = t.spec();
        ProtocolVars& v = t.vars();
        QConstantVars& qv = v.q_constant;
        const double rate = v.rate;
        v.test.progress = 0.3 * std::min(1.0, sp.q / spec.q_target);
        if (sp.q < spec.q_target) {
            if (t.record_due(sp.q, spec.q_target * 3)) t.record_row();
            // A chunk raises q by several percent on a fast small sample: the chunk that would
            // pass the target is cut to the steps that the last chunk's pace needs to reach it,
            // so that the constant-q path starts at q_target, not above it.
            const double dq_per_step =
                (sp.q - qv.q_prev.value_or(sp.q)) / double(v.test.last_chunk_steps);
            qv.q_prev = sp.q;
            if (dq_per_step > 0 && sp.q + dq_per_step * chunk_steps > spec.q_target)
                v.test.next_chunk_steps = static_cast<std::int64_t>(
                    std::max(1.0, std::ceil((spec.q_target - sp.q) / dq_per_step)));
            return;
        }
        t.record_row();
        // Eq. 18: all three stresses decrease at the same rate c < 0, q constant.
        const double p0 = v.test.p0;
        const double c = spec.stress_rate < 0 ? spec.stress_rate : -p0 * rate;
        qv.c = c;
        Scene& s = t.scene();
        auto& ctl = s.controller;
        ctl.max_strain_rate = 2 * spec.collapse_strain_rate_factor * rate;
        for (int a = 0; a < 3; ++a)
            ctl.axes[a] =
                AxisControl::stress_on_axis(a, a == 0 ? p0 + spec.q_target : p0, c, s.time);
        qv.eps1_b = sp.eps[0];
        qv.time_b = s.time;
        qv.epsv_min = sp.eps_v;
        store_peak(t, sp);
        v.test.next_record = 0;
        t.set_phase(test_second);
    }

    /// q held while p decreases: the dilation peak, then collapse.
    static void hold_q(ElementTest& t, const StatePoint& sp) {
        const TestSpec& spec = t.spec();
        ProtocolVars& v = t.vars();
        QConstantVars& qv = v.q_constant;
        const double time = t.scene().time;
        // Collapse: the axial strain rate runs away (the servo can no longer hold q).
        const double eps1_rate = (sp.eps[0] - qv.eps1_prev.value_or(sp.eps[0])) /
                                 (time - qv.time_prev.value_or(time - 1));
        qv.eps1_prev = sp.eps[0];
        qv.time_prev = time;
        const double p0 = v.test.p0;
        v.test.progress = 0.3 + 0.7 * std::min(1.0, (p0 - sp.p) / p0);
        // Rows every p0 / records of p and every 0.1 % of eps1: a collapse runs on in eps1 while
        // p hardly moves, and R-fig12-collapse (docs/readings.md) is read off these rows.
        const bool strain_due = !qv.eps1_row || std::abs(sp.eps[0] - *qv.eps1_row) >= 1e-3;
        if (t.record_due(p0 - sp.p, p0) || strain_due) {
            t.record_row();
            qv.eps1_row = sp.eps[0];
        }
        if (sp.eps_v < qv.epsv_min) {
            qv.epsv_min = sp.eps_v;
            store_peak(t, sp);
        }
        // Collapse (Fig. 12): past the dilation peak the axial strain runs away while q is held;
        // either the axial strain rate exceeds collapse_strain_rate_factor x the reference rate,
        // or eps1 has grown by collapse_strain since the dilation peak.
        auto& sm = t.summary();
        const double eps1_peak = sm["dilation_peak"]["eps1"].get<double>();
        const bool collapsed = eps1_rate > spec.collapse_strain_rate_factor * v.rate ||
                               sp.eps[0] - eps1_peak > spec.collapse_strain;
        if (collapsed || sp.eps[0] >= spec.axial_strain_max || sp.p < 0.01 * p0) {
            sm["collapsed"] = collapsed;
            sm["state_at_collapse"] = {{"p_kPa", sp.p / kPa},
                                       {"q_kPa", sp.q / kPa},
                                       {"eps1", sp.eps[0]},
                                       {"eps_v", sp.eps_v}};
            t.finish();
        }
    }
};

} // namespace

std::unique_ptr<LoadingPath> make_q_constant_path() {
    return std::make_unique<QConstant>();
}

} // namespace vsl::jobs
