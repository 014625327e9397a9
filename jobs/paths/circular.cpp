// The circular stress path (Eqs. 16-17): a preliminary compression at constant p up to
// I2 = i2_sigma toward the start Lode angle, then the Lode angle turned at constant p and I2.
#include "jobs/element_test.hpp"
#include "jobs/paths/loading_path.hpp"

#include <cmath>

namespace vsl::jobs {

namespace {

/// Eq. 17 targets with their time derivatives over the next chunk.
void set_circular_targets(ElementTest& t, double i2, double i2_rate, double lode_deg,
                          double lode_rate_deg) {
    Scene& s = t.scene();
    const double p0 = t.vars().test.p0;
    const double k = std::sqrt(2.0 / 3.0);
    for (int a = 0; a < 3; ++a) {
        const double phi = (lode_deg - 120.0 * a) * pi / 180;
        const double target = p0 + k * i2 * std::cos(phi);
        const double rate =
            k * i2_rate * std::cos(phi) - k * i2 * std::sin(phi) * lode_rate_deg * pi / 180;
        s.controller.axes[a] = AxisControl::stress_on_axis(a, target, rate, s.time);
    }
}

class Circular final : public LoadingPath {
  public:
    void setup(ElementTest& t, double rate, double) override {
        // Preliminary compression at constant p toward the start Lode angle (Eq. 17).
        const TestSpec& spec = t.spec();
        CircularVars& cv = t.vars().circular;
        const double i2_rate = spec.i2_sigma * rate / 0.01;
        cv.i2_rate = i2_rate;
        // Default: one turn in the time of 10 % strain at the reference rate.
        cv.lode_rate = spec.lode_rate > 0 ? spec.lode_rate : 360.0 * rate / 0.1;
        cv.i2_now = 0;
        set_circular_targets(t, 0, i2_rate, spec.lode_start_deg, 0);
    }

    void chunk(ElementTest& t, const StatePoint& sp) override {
        const TestSpec& spec = t.spec();
        ProtocolVars& v = t.vars();
        CircularVars& cv = v.circular;
        const double dt_chunk = chunk_steps * t.scene().dt();
        if (t.phase() == test_main) {
            double i2 = cv.i2_now + cv.i2_rate * dt_chunk;
            v.test.progress = 0.1 * std::min(1.0, sp.i2 / spec.i2_sigma);
            if (t.record_due(sp.i2, spec.i2_sigma * 10)) t.record_row();
            if (i2 >= spec.i2_sigma) {
                i2 = spec.i2_sigma;
                if (std::abs(sp.i2 - spec.i2_sigma) < 0.01 * spec.i2_sigma) {
                    cv.lode_now = spec.lode_start_deg;
                    v.test.next_record = 0;
                    t.set_phase(test_second);
                    t.record_row();
                }
            }
            cv.i2_now = i2;
            set_circular_targets(t, i2, i2 < spec.i2_sigma ? cv.i2_rate : 0.0, spec.lode_start_deg,
                                 0);
            return;
        }
        const double lode = cv.lode_now + cv.lode_rate * dt_chunk;
        cv.lode_now = lode;
        const double span = spec.lode_end_deg - spec.lode_start_deg;
        v.test.progress = 0.1 + 0.9 * (lode - spec.lode_start_deg) / span;
        if (t.record_due(lode - spec.lode_start_deg, span)) t.record_row();
        if (lode >= spec.lode_end_deg) {
            t.finish();
            return;
        }
        set_circular_targets(t, spec.i2_sigma, 0.0, lode, cv.lode_rate);
    }

    void extremes(ElementTest& t, const StatePoint& sp) override {
        if (t.phase() != test_second) return;
        const TestSpec& spec = t.spec();
        const double p0 = t.vars().test.p0;
        ConstraintErrors& e = t.vars().errors;
        worst(e.max_p_error, std::abs(sp.p - p0) / p0);
        worst(e.max_i2_error, std::abs(sp.i2 - spec.i2_sigma) / spec.i2_sigma);
    }
};

} // namespace

std::unique_ptr<LoadingPath> make_circular_path() {
    return std::make_unique<Circular>();
}

} // namespace vsl::jobs
