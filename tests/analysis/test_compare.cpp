// Curve comparison: resampling on the common x range, RMS / max / error at the reference's peak.
#include "analysis/compare.hpp"

#include <catch2/catch.hpp>

#include <cmath>
#include <stdexcept>

using namespace vsl::analysis;

TEST_CASE("resample interpolates linearly and clamps at the ends", "[service][compare]") {
    const std::vector<double> x = {0, 1, 1, 3}, y = {0, 10, 20, 40};
    const auto r = resample(x, y, {-1, 0, 0.5, 1, 2, 3, 9});
    CHECK(r == std::vector<double>{0, 0, 5, 20, 30, 40, 40});
}

TEST_CASE("compare_curves on the shared x range", "[service][compare]") {
    Curve ref{"ref", {0, 1, 2, 3, 4}, {0, 2, 4, 2, 0}}; // peak 4 at x = 2
    Curve a{"a", {0.5, 2, 3.5}, {1, 5, 1}};             // covers [0.5, 3.5]
    Curve b{"b", {4, 3, 2, 1, 0}, {1, 3, 5, 3, 1}};     // decreasing x, = ref + 1
    Curve gaps{"g", {0, NAN, 1, 2, 3, 4}, {1, 7, 3, 5, INFINITY, 1}};
    const Comparison c = compare_curves({ref, a, b, gaps}, 0, 7);
    REQUIRE(c.grid.size() == 7);
    CHECK(c.grid.front() == 0.5);
    CHECK(c.grid.back() == 3.5);
    CHECK(c.metrics[0].rms == 0);
    CHECK(c.metrics[2].rms == Approx(1));
    CHECK(c.metrics[2].max_abs == Approx(1));
    CHECK(c.metrics[2].error_at_peak == Approx(1));
    CHECK(c.metrics[2].peak_x == Approx(2));
    CHECK(c.metrics[2].peak_y == Approx(5));
    CHECK(c.metrics[1].error_at_peak == Approx(1)); // a(2) = 5 against ref(2) = 4
    // the NaN and inf rows are dropped: gaps is ref + 1 on its finite points except near x=3
    CHECK(c.metrics[3].error_at_peak == Approx(1));
}

TEST_CASE("compare_curves refuses what it cannot do, saying which curve", "[service][compare]") {
    Curve ok{"ok", {0, 1}, {0, 1}};
    Curve point{"point", {1, 1, NAN}, {2, 2, 3}};
    Curve far{"far", {5, 6}, {0, 1}};
    auto message = [](const std::vector<Curve>& cs) {
        try {
            compare_curves(cs, 0, 10);
        } catch (const std::invalid_argument& e) {
            return std::string(e.what());
        }
        return std::string();
    };
    CHECK(message({ok, point}).find("point: needs at least two distinct finite points") == 0);
    CHECK(message({ok, far}).find("share no x range") != std::string::npos);
    CHECK_THROWS_AS(compare_curves({ok}, 1, 10), std::invalid_argument);
    CHECK_THROWS_AS(compare_curves({ok}, 0, 1), std::invalid_argument);
}

TEST_CASE("curves whose x turns back are compared as paths", "[service][compare]") {
    // a unit square traversed twice (as a cyclic q-p' path loops) and a square 0.1 larger on
    // every side: the edges are 0.1 apart, the corners 0.1 sqrt(2)
    Curve ref{"ref", {}, {}}, wider{"wider", {}, {}}, same{"same", {}, {}};
    const double sq[5][2] = {{0, 0}, {1, 0}, {1, 1}, {0, 1}, {0, 0}};
    for (int loop = 0; loop < 2; ++loop)
        for (const auto& v : sq) {
            ref.x.push_back(v[0]);
            ref.y.push_back(v[1]);
            wider.x.push_back(v[0] * 1.2 - 0.1);
            wider.y.push_back(v[1] * 1.2 - 0.1);
        }
    same = ref;
    same.label = "same";
    std::reverse(same.x.begin(), same.x.end()); // the direction of travel does not matter
    std::reverse(same.y.begin(), same.y.end());
    const Comparison c = compare_curves({ref, wider, same}, 0, 400);
    CHECK(c.mode == CompareMode::path);
    CHECK(c.grid.empty());
    CHECK(c.metrics[0].rms == 0);
    CHECK(c.metrics[2].max_abs < 1e-12);
    CHECK(c.metrics[1].max_abs == Approx(0.1 * std::sqrt(2.0)).margin(2e-3));
    CHECK(c.metrics[1].rms > 0.1);
    CHECK(c.metrics[1].rms < 0.1 * std::sqrt(2.0));
    CHECK(c.metrics[1].peak_y == Approx(1.1));
    CHECK(c.metrics[1].error_at_peak == Approx(0.1));

    // distances are in fractions of the reference's extent on each axis: stretching the units of
    // both curves leaves them unchanged
    for (auto* k : {&ref, &wider})
        for (double& y : k->y) y *= 1000;
    const Comparison kpa = compare_curves({ref, wider}, 0, 400);
    CHECK(kpa.metrics[1].rms == Approx(c.metrics[1].rms).epsilon(1e-9));
}
