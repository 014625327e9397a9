// The stress-proportional true-triaxial path (Eqs. 13-15): eps1 driven through the turning
// points while sigma2 and sigma3 are servo-controlled so that b and p = p0 stay constant.
#include "jobs/element_test.hpp"
#include "jobs/paths/loading_path.hpp"

#include <cmath>

namespace vsl::jobs {

namespace {

class Proportional final : public LoadingPath {
  public:
    void setup(ElementTest& t, double rate, double p0) override {
        // eps1 driven through the turning points; sigma2 and sigma3 servo-controlled so that b
        // (Eq. 13) and p = p0 stay constant (Eqs. 14-15 are their solution).
        const TestSpec& spec = t.spec();
        const double b = spec.b;
        auto& ctl = t.scene().controller;
        t.vars().proportional.turn = 0;
        ctl.axes[0] = AxisControl::rate(spec.strain_turning_points[0] >= 0 ? rate : -rate);
        ctl.axes[1] = AxisControl::combination(Vec3(-b, 1, b - 1), 0.0);
        ctl.axes[2] = AxisControl::combination(Vec3::Constant(1.0 / 3), p0);
    }

    void chunk(ElementTest& t, const StatePoint& sp) override {
        const auto& turns = t.spec().strain_turning_points;
        ProtocolVars& v = t.vars();
        const auto k = static_cast<std::size_t>(v.proportional.turn);
        const double goal = turns[k];
        const double prev = k == 0 ? 0.0 : turns[k - 1];
        const bool up = goal >= prev;
        // Progress along the strain path: legs done, plus the part of the current one.
        double total = 0, done = std::abs(sp.eps[0] - prev);
        for (std::size_t i = 0; i < turns.size(); ++i) {
            const double leg = std::abs(turns[i] - (i ? turns[i - 1] : 0.0));
            total += leg;
            if (i < k) done += leg;
        }
        v.test.progress = done / total;
        if (t.record_due(done, total)) t.record_row();
        if ((up && sp.eps[0] >= goal) || (!up && sp.eps[0] <= goal)) {
            t.record_row();
            if (k + 1 == turns.size()) {
                t.finish();
                return;
            }
            v.proportional.turn = static_cast<std::int64_t>(k + 1);
            t.scene().controller.axes[0] =
                AxisControl::rate(turns[k + 1] >= goal ? v.rate : -v.rate);
        }
    }

    void extremes(ElementTest& t, const StatePoint& sp) override {
        const double p0 = t.vars().test.p0;
        ConstraintErrors& e = t.vars().errors;
        worst(e.max_p_error, std::abs(sp.p - p0) / p0);
        // b relative to the deviator: |(s2 - s3) - b (s1 - s3)| / |s1 - s3|, where the deviator
        // is at least half of p0. b (Eq. 13) is undefined where s1 = s3, which the unloading legs
        // cross: there the sample's stress noise (1 to 3 kPa on 500 spheres at 500 kPa) over a
        // small deviator measured the sampling of the records, not the servo: 0.7 % to 3.7 %
        // between two dt_safety with the same absolute error (docs/time_step.md), and, above
        // 0.2 p0, 1.6 % at a record that fell on a deviator of 184 kPa and 3.2 % at one that fell
        // on 102 kPa, both about 3 kPa off, in two runs of the same sample.
        const double s13 = std::abs(sp.sigma[0] - sp.sigma[2]);
        if (s13 > 0.5 * p0)
            worst(e.max_b_error,
                  std::abs((sp.sigma[1] - sp.sigma[2]) - t.spec().b * (sp.sigma[0] - sp.sigma[2])) /
                      s13);
    }
};

} // namespace

std::unique_ptr<LoadingPath> make_proportional_path() {
    return std::make_unique<Proportional>();
}

} // namespace vsl::jobs
