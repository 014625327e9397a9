// The small-strain shear modulus of an isotropic sample by two loading paths (issue 39): a
// drained simple shear (tau / gamma12, s11 held by the servo, the two other normal strains
// held) and a drained triaxial compression (q / (3 eps_q), the lateral stresses held). For an
// isotropic elastic medium both are G; a random packing is isotropic only on average, so the
// two agree within the scatter of G over draws, not sample by sample.
#include "fixtures.hpp"

#include <cmath>
#include <numeric>

using namespace vsl::jobs;
using namespace vsl::jobs::test;

namespace {

constexpr double probe_strain = 1e-4; // the engineering shear strain both secants are read at
constexpr double strain_end = 2e-4;

/// The secant d(stress) / d(strain) from the first row to where `strain` reaches probe_strain
/// (linear between the rows around it).
double secant(const Series& m, const std::vector<double>& strain,
              const std::vector<double>& stress) {
    for (std::size_t i = 1; i < m.rows(); ++i) {
        const double a = strain[i - 1] - strain[0], b = strain[i] - strain[0];
        if (b < probe_strain) continue;
        const double w = (probe_strain - a) / (b - a);
        const double s = stress[i - 1] + w * (stress[i] - stress[i - 1]);
        return (s - stress[0]) / probe_strain;
    }
    FAIL("the test ended below the probe strain");
    return 0;
}

nlohmann::json sample(int seed) {
    nlohmann::json g = generation(0.37, 0, 300, 500, seed);
    g.erase("kind");
    return {{"generate", g}};
}

nlohmann::json numerics() {
    return {{"inertial_number", 0.002}, {"records", 80}};
}

/// G from q / (3 eps_q) = q / (2 (eps1 - eps3)): eps1 - eps3 is the triaxial test's
/// engineering shear strain, the one the simple shear's gamma12 is compared at.
double triaxial_G(int seed) {
    const nlohmann::json spec = {{"kind", "drained"},
                                 {"sample", sample(seed)},
                                 {"p0_kPa", 300},
                                 {"axial_strain_max", strain_end},
                                 {"numerics", numerics()}};
    const JobOutput o = run(spec);
    const Series& m = main_series(o);
    std::vector<double> gamma(m.rows()), q = m.column("q_kPa");
    for (std::size_t i = 0; i < m.rows(); ++i) gamma[i] = m.column("eps1")[i] - m.column("eps3")[i];
    return secant(m, gamma, q) / 2;
}

double simple_shear_G(int seed) {
    const nlohmann::json spec = {{"kind", "program"},
                                 {"sample", sample(seed)},
                                 {"p0_kPa", 300},
                                 {"stages",
                                  {{{"name", "shear"},
                                    {"control",
                                     {{"11", {{"target_kPa", 300}}},
                                      {"22", {{"rate", 0}}},
                                      {"33", {{"rate", 0}}},
                                      {"12", {{"rate", 1}}}}},
                                    {"stop", {{"gamma12_above", strain_end}}}}}},
                                 {"numerics", numerics()}};
    const JobOutput o = run(spec);
    const Series& m = main_series(o);
    return secant(m, m.column("gamma12"), m.column("s12_kPa"));
}

double mean(const std::vector<double>& v) {
    return std::accumulate(v.begin(), v.end(), 0.0) / double(v.size());
}

double sd(const std::vector<double>& v) {
    const double m = mean(v);
    double s = 0;
    for (double x : v) s += (x - m) * (x - m);
    return std::sqrt(s / double(v.size() - 1));
}

} // namespace

TEST_CASE("the small-strain shear modulus from simple shear equals the triaxial one within "
          "the draws' scatter",
          "[jobs][program]") {
    std::vector<double> ss, tx;
    for (int seed = 1; seed <= 4; ++seed) {
        ss.push_back(simple_shear_G(seed));
        tx.push_back(triaxial_G(seed));
        UNSCOPED_INFO("seed " << seed << ": G simple shear " << ss.back() << " kPa, triaxial "
                              << tx.back() << " kPa");
    }
    const double scatter = std::sqrt((sd(ss) * sd(ss) + sd(tx) * sd(tx)) / 2);
    UNSCOPED_INFO("mean G: simple shear " << mean(ss) << ", triaxial " << mean(tx)
                                          << ", scatter over draws " << scatter);
    for (double g : ss) CHECK(g > 0);
    for (double g : tx) CHECK(g > 0);
    // Not a vacuous bound: the scatter itself is a small part of G.
    CHECK(scatter < 0.2 * mean(tx));
    CHECK(std::abs(mean(ss) - mean(tx)) < 2 * scatter);
}
