// A calibration's errors: zero on the reference itself, a shift of q read as that shift over
// the reference's range, and the end and start windows seeing only their own part of the curve.
#include "analysis/calibration_errors.hpp"

#include <catch2/catch.hpp>

using namespace vsl::analysis;

namespace {

TestCurves line_curves() {
    TestCurves c;
    for (int i = 0; i <= 100; ++i) {
        const double e = 0.001 * i; // eps1 to 10 %
        c.eps1.push_back(e);
        c.q_kPa.push_back(1000 * e); // q range 100 kPa
        c.eps_v.push_back(-0.2 * e); // eps_v range 0.02
    }
    return c;
}

} // namespace

TEST_CASE("calibration errors are RMS errors over the reference's range",
          "[analysis][calibration]") {
    const TestCurves ref = line_curves();
    const auto same = calibration_errors(ref, ref);
    for (const char* t : {"q", "ev", "q_end", "q_start"}) CHECK(same[t].get<double>() == 0);

    TestCurves shifted = ref;
    for (double& q : shifted.q_kPa) q += 10; // 10 kPa over a 100 kPa range
    const auto e = calibration_errors(shifted, ref);
    CHECK(e["q"].get<double>() == Approx(0.1));
    CHECK(e["q_end"].get<double>() == Approx(0.1));
    CHECK(e["ev"].get<double>() == 0);

    // q wrong only beyond eps1 = 8 %: the end window sees it, the start window does not
    TestCurves late = ref;
    for (std::size_t i = 0; i < late.eps1.size(); ++i)
        if (late.eps1[i] > 0.08) late.q_kPa[i] += 20;
    const auto l = calibration_errors(late, ref);
    CHECK(l["q_start"].get<double>() == 0);
    CHECK(l["q_end"].get<double>() > l["q"].get<double>());

    const auto f = fitted_curves(shifted, ref, 11);
    CHECK(f["eps1"].size() == 11);
    CHECK(f["q_kPa"]["sim"][5].get<double>() - f["q_kPa"]["ref"][5].get<double>() == Approx(10));
}
