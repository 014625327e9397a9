// Sample generation, section 4.1: the three steps and the Fig. 5 trends.
#include "fixtures.hpp"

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

TEST_CASE("adhesion raises z0 of a dense sample at the same porosity (Fig. 5, dense)",
          "[jobs][generation]") {
    // Averaged over two seeds to stay above the scatter of 500-sphere samples. The loose branch
    // of Fig. 5 (z0 falling with adhesion at a fixed n0 = 0.41) needs n_t tuned per adhesion so
    // that n0 matches; at a fixed n_t our samples show z0 rising with adhesion (see the notes).
    auto z0 = [](double nt, double adhesion) {
        double z = 0, n = 0;
        for (int seed : {1, 2}) {
            const auto meta = run(generation(nt, adhesion, 300, 500, seed)).sample->meta;
            z += meta["z0"].get<double>() / 2;
            n += meta["n0"].get<double>() / 2;
        }
        return std::pair{z, n};
    };
    const auto [z_low, n_low] = z0(0.37, 0);
    const auto [z_high, n_high] = z0(0.37, 300);
    CHECK(std::abs(n_low - n_high) < 0.01); // same density, different connectivity
    CHECK(z_high > z_low + 0.1);
}
