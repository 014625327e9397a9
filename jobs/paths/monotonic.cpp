// Monotonic triaxial compression: drained (sigma2 = sigma3 = p0 held, Figs. 7-8) or undrained
// (isochoric, eps2 = eps3 = -eps1 / 2, section 6.1), eps1 at the reference rate up to
// axial_strain_max.
#include "jobs/element_test.hpp"
#include "jobs/paths/loading_path.hpp"

namespace vsl::jobs {

namespace {

void monotonic_chunk(ElementTest& t, const StatePoint& sp) {
    const double emax = t.spec().axial_strain_max;
    t.vars().test.progress = sp.eps[0] / emax;
    if (t.record_due(sp.eps[0], emax)) t.record_row();
    if (sp.eps[0] >= emax) t.finish();
}

class Drained final : public LoadingPath {
  public:
    void setup(ElementTest& t, double rate, double p0) override {
        start_drained_compression(t, rate, p0);
    }
    void chunk(ElementTest& t, const StatePoint& sp) override { monotonic_chunk(t, sp); }
    void extremes(ElementTest& t, const StatePoint& sp) override { track_lateral_stress(t, sp); }
};

class Undrained final : public LoadingPath {
  public:
    void setup(ElementTest& t, double rate, double) override {
        // Isochoric: eps2 = eps3 = -eps1 / 2 (section 6.1).
        auto& ctl = t.scene().controller;
        ctl.axes[0] = AxisControl::rate(rate);
        ctl.axes[1] = AxisControl::following(Vec3(-0.5, 0, 0));
        ctl.axes[2] = AxisControl::following(Vec3(-0.5, 0, 0));
    }
    void chunk(ElementTest& t, const StatePoint& sp) override { monotonic_chunk(t, sp); }
    void extremes(ElementTest&, const StatePoint&) override {}
};

} // namespace

void start_drained_compression(ElementTest& t, double rate, double p0) {
    // sigma2 = sigma3 = p0 held, eps1 at a constant rate (Figs. 7-8).
    auto& ctl = t.scene().controller;
    ctl.axes[0] = AxisControl::rate(rate);
    ctl.axes[1] = AxisControl::stress_on_axis(1, p0);
    ctl.axes[2] = AxisControl::stress_on_axis(2, p0);
}

void track_lateral_stress(ElementTest& t, const StatePoint& sp) {
    const double p0 = t.vars().test.p0;
    worst(t.vars().errors.max_lateral_stress_error,
          std::max(std::abs(sp.sigma[1] - p0), std::abs(sp.sigma[2] - p0)) / p0);
}

std::unique_ptr<LoadingPath> make_drained_path() {
    return std::make_unique<Drained>();
}
std::unique_ptr<LoadingPath> make_undrained_path() {
    return std::make_unique<Undrained>();
}

} // namespace vsl::jobs
