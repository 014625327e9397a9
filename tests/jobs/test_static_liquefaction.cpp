// The static-liquefaction study's robust effect (docs/static_liquefaction.md): at Table 1's
// loose n0 the bond's reading sets the connectivity, and the connectivity sets the collapse.
#include "fixtures.hpp"

using namespace vsl::jobs;
using namespace vsl::jobs::test;

namespace {

/// Section 4.1's loose recipe at the study's generation rate (I = 3e-4, density x100).
nlohmann::json loose_generation(double n_t, double adhesion_kpa, bool fragile) {
    auto g = generation(n_t, adhesion_kpa, 300, 1000, 1);
    g["numerics"]["inertial_number"] = 3e-4;
    if (fragile) g["protocol"] = {{"adhesion_lost_at_first_slip", true}};
    return g;
}

} // namespace

TEST_CASE("a fragile bond leaves the loose sample at Table 1's n0 with far fewer contacts",
          "[jobs][generation][static_liquefaction]") {
    // The map (2000 spheres, three draws): kept bonds give 2C/N 2.77-3.00 and 29-33 % rattlers
    // at every sigma_A from 1 to 30 MPa, fragile ones 1.95-2.20 and 47-50 %; at 1000 spheres,
    // four draws each, 2.75-2.87 against 1.80-2.09. The gap (0.6 or more) is ten times the
    // draws' scatter of 2C/N, so one draw decides it. The collapse itself is not asserted: at
    // this size it is one draw's accident (a kept-bond draw of 1000 spheres collapsed, a fragile
    // one held at 0.19 p0).
    const JobOutput kept = run(loose_generation(0.4450, 30000, false));
    const JobOutput fragile = run(loose_generation(0.4465, 3000, true));
    const auto& k = kept.summary;
    const auto& f = fragile.summary;
    INFO("kept: " << k.dump() << "\nfragile: " << f.dump());
    // Both at Table 1's n0 (0.444) within R-n0's 0.003.
    CHECK(std::abs(k["n0"].get<double>() - 0.444) < 0.003);
    CHECK(std::abs(f["n0"].get<double>() - 0.444) < 0.003);
    CHECK(f["z0"].get<double>() < k["z0"].get<double>() - 0.4);
    CHECK(f["microstructure"]["rattlers"].get<double>() >
          k["microstructure"]["rattlers"].get<double>() + 0.08);
    // The kept bond at 30 MPa is the map's nearest to Table 1's 2C/N 2.73 (R-z0).
    CHECK(std::abs(k["z0"].get<double>() - 2.73) < 0.25);
}
