// Sample generation, section 4.1: the three steps and the Fig. 5 trends.
#include "fixtures.hpp"

#include "jobs/generation.hpp"

using namespace vsl::jobs;
using namespace vsl::jobs::test;

TEST_CASE("generation reaches p0 at equilibrium with a porosity that follows n_t",
          "[jobs][generation]") {
    // Tolerances: p within 1 % of p0 (the stated equilibrium criterion), unbalanced force ratio
    // below 0.01, and n0 within 0.015 of n_t (step 3 shifts the porosity slightly, section 4.1).
    for (std::int64_t id : {1, 2}) {
        const auto& meta = samples().at(id).meta;
        INFO(meta.dump());
        CHECK(std::abs(meta["p_kPa"].get<double>() - 300) <= 3.0);
        CHECK(meta["unbalanced"].get<double>() < 0.01);
        const double nt = meta["target_porosity"], n0 = meta["n0"];
        CHECK(std::abs(n0 - nt) < 0.015);
    }
    CHECK(samples().at(2).meta["n0"].get<double>() >
          samples().at(1).meta["n0"].get<double>() + 0.05);
}

TEST_CASE("generation history records the three steps", "[jobs][generation]") {
    const JobOutput o = run(generation(0.37, 300)); // p > p0 after step 1: step 2 runs
    const Series& h = o.series.at(0);
    REQUIRE(h.name == "generation");
    const auto& step = h.column("step");
    CHECK(std::count(step.begin(), step.end(), 1.0) > 0);
    CHECK(std::count(step.begin(), step.end(), 2.0) > 0);
    CHECK(std::count(step.begin(), step.end(), 3.0) > 0);
    CHECK(o.summary.contains("step1"));
    CHECK(o.summary.contains("step2"));
    // Adhesion is zero after step 2, and the final state is at p0.
    CHECK(h.column("sigma_A_kPa").back() == 0.0);
}

namespace {

/// z0 and n0 averaged over two seeds, to stay above the scatter of 500-sphere samples.
std::pair<double, double> mean_z0_n0(double nt, double adhesion_kpa) {
    double z = 0, n = 0;
    for (int seed : {1, 2}) {
        const auto meta = run(generation(nt, adhesion_kpa, 300, 500, seed)).sample->meta;
        z += meta["z0"].get<double>() / 2;
        n += meta["n0"].get<double>() / 2;
    }
    return {z, n};
}

} // namespace

TEST_CASE("adhesion raises z0 of a dense sample at the same porosity (Fig. 5, dense)",
          "[jobs][generation]") {
    const auto [z_low, n_low] = mean_z0_n0(0.37, 0);
    const auto [z_high, n_high] = mean_z0_n0(0.37, 300);
    CHECK(std::abs(n_low - n_high) < 0.01); // same density, different connectivity
    CHECK(z_high > z_low + 0.1);
}

TEST_CASE("adhesion lowers z0 of a loose sample at the same porosity (Fig. 5, loose)",
          "[jobs][generation]") {
    // Section 4.1: a loose state needs a high adhesion, and over that range adhesion keeps an
    // open structure whose connectivity falls as adhesion grows. Measured (500 spheres, n_t 0.41,
    // seeds 1-3): z0 about 3.3, 2.9 and 2.1 at 1, 3 and 10 MPa, n0 0.405-0.410 throughout.
    // Below 1 MPa z0 rises with adhesion, the dense branch's behaviour.
    const auto [z1, n1] = mean_z0_n0(0.41, 1000);
    const auto [z3, n3] = mean_z0_n0(0.41, 3000);
    const auto [z10, n10] = mean_z0_n0(0.41, 10000);
    INFO("z0 " << z1 << " " << z3 << " " << z10 << "  n0 " << n1 << " " << n3 << " " << n10);
    CHECK(std::abs(n1 - n10) < 0.01);
    CHECK(std::abs(n3 - n10) < 0.01);
    CHECK(z3 < z1 - 0.1);
    CHECK(z10 < z3 - 0.3);
}

TEST_CASE("step 3's progress moves toward equilibrium on a log scale, the laggard's",
          "[jobs][generation]") {
    const Equilibrium eq{.unbalanced = 0.01, .stress_tolerance = 0.01};
    CHECK(equilibrium_progress(1.0, 1.0, eq) == 0);
    CHECK(equilibrium_progress(2.0, 0.5, eq) == 0); // further off than a whole p0
    CHECK(equilibrium_progress(0.1, 0.1, eq) == Approx(0.5));
    CHECK(equilibrium_progress(0.1, 0.001, eq) == Approx(0.5)); // the stress lags
    CHECK(equilibrium_progress(0.005, 0.1, eq) == Approx(0.5)); // the unbalanced force lags
    CHECK(equilibrium_progress(0.01, 0.01, eq) == 1);
    CHECK(equilibrium_progress(0.001, 0.002, eq) == 1);
}
