// Bad specs are rejected before queuing, each problem naming its field and the allowed range.
#include "fixtures.hpp"

using namespace vsl::jobs;
using namespace vsl::jobs::test;

namespace {
std::vector<Problem> problems_of(const nlohmann::json& j) {
    return validate_spec(j);
}

bool names(const std::vector<Problem>& p, const std::string& field, const std::string& text) {
    for (const auto& x : p)
        if (x.field == field && x.message.find(text) != std::string::npos) return true;
    return false;
}
} // namespace

TEST_CASE("valid specs pass and canonicalise with their defaults", "[jobs][spec]") {
    CHECK(problems_of(generation(0.4, 10)).empty());
    const JobSpec s = parse_ok(test_spec("drained", 3));
    const auto c = canonical_spec(s);
    CHECK(c["kind"] == "drained");
    CHECK(c["sample"]["id"] == 3);
    CHECK(c["axial_strain_max"] == 0.2);
    CHECK(c["numerics"]["damping"] == 0.2);
    // The canonical form parses back to itself.
    CHECK(canonical_spec(parse_ok(c)) == c);
}

TEST_CASE("every problem is reported at once, naming the field and range", "[jobs][spec]") {
    nlohmann::json j = generation(1.2, -5);
    j["spheres"] = 0;
    j["colour"] = "blue";
    j["contact"] = {{"mu_min", 0.9}, {"mu_max", 0.5}};
    const auto p = problems_of(j);
    CHECK(names(p, "spheres", "[50, 200000]"));
    CHECK(names(p, "target_porosity", "(0, 1)"));
    CHECK(names(p, "adhesion_kPa", "[0,"));
    CHECK(names(p, "colour", "unknown field"));
    CHECK(names(p, "contact.mu_min", "<= mu_max"));
    CHECK(p.size() >= 5);
}

TEST_CASE("the preparation protocol is read, checked and kept in the canonical spec",
          "[jobs][spec]") {
    auto j = generation(0.4, 0);
    CHECK_FALSE(canonical_spec(parse_ok(j)).contains("protocol")); // the default
    j["protocol"] = {{"grading", "volume"}, {"step3_constant_mu", -1}, {"adhesion_ramp_strain", 0}};
    const auto p = problems_of(j);
    CHECK(names(p, "protocol.grading", "mass"));
    CHECK(names(p, "protocol.step3_constant_mu", "[0, 10]"));
    CHECK(names(p, "protocol.adhesion_ramp_strain", ", 1]"));
    j["protocol"] = {
        {"grading", "number"}, {"rolling_in_steps_1_2", false}, {"step3_constant_mu", 0.5}};
    CHECK_FALSE(canonical_spec(parse_ok(j))["protocol"].contains("adhesion_lost_at_first_slip"));
    j["protocol"]["adhesion_lost_at_first_slip"] = true;
    const auto c = canonical_spec(parse_ok(j));
    CHECK(c["protocol"]["adhesion_lost_at_first_slip"] == true);
    CHECK(c["protocol"]["grading"] == "number");
    CHECK(c["protocol"]["rolling_in_steps_1_2"] == false);
    CHECK(c["protocol"]["step3_constant_mu"] == 0.5);
    CHECK(canonical_spec(parse_ok(c)) == c);
}

TEST_CASE("sphere count above the limit, bad kinds and test fields", "[jobs][spec]") {
    auto j = generation(0.4, 0);
    j["spheres"] = 10000000;
    CHECK(names(problems_of(j), "spheres", "[50, 200000]"));
    CHECK(names(problems_of({{"kind", "shear_box"}}), "kind", "allowed"));
    CHECK(names(problems_of(nlohmann::json::object()), "kind", "required"));
    auto c = test_spec("cyclic_undrained", 1);
    c["q_cyc_kPa"] = -10;
    CHECK(names(problems_of(c), "q_cyc_kPa", "(0,"));
    auto d = test_spec("cyclic_undrained", 1);
    CHECK(names(problems_of(d), "q_cyc_kPa",
                "exactly one of q_cyc_kPa (kPa) and cyclic_stress_ratio"));
    d["cyclic_stress_ratio"] = 6;
    CHECK(names(problems_of(d), "cyclic_stress_ratio", "(0, 5]"));
    d["cyclic_stress_ratio"] = 0.1;
    CHECK(problems_of(d).empty());
    d["softening_ratio"] = 1; // a half cycle that strains no more than the first is no onset
    CHECK(names(problems_of(d), "softening_ratio", "(1, 1000]"));
    d.erase("softening_ratio");
    d["q_cyc_kPa"] = 60;
    CHECK(names(problems_of(d), "q_cyc_kPa", "exactly one"));
    CHECK(problems_of(d).size() == 1); // not a second, false "unknown field" on q_cyc_kPa
    auto by_job = test_spec("drained", 1);
    by_job["sample"] = {{"job", 0}};
    CHECK(names(problems_of(by_job), "sample.job", "[1,"));
    auto e = test_spec("drained", 1);
    e["sample"] = {{"id", 1}, {"generate", generation(0.4, 0)}};
    CHECK(names(problems_of(e), "sample", "exactly one"));
    auto f = test_spec("drained", 1);
    f["sample"] = {{"generate", {{"spheres", 10}, {"target_porosity", 0}}}};
    CHECK(names(problems_of(f), "sample.generate.target_porosity", "(0, 1)"));
    auto g = test_spec("circular", 1);
    g["I2_kPa"] = 100;
    g["lode_end_deg"] = -200;
    CHECK(names(problems_of(g), "lode_end_deg", "larger"));
}

TEST_CASE("a job that fails while running says why", "[jobs][spec]") {
    // Unknown sample id: validation passes (the store checks ids before queuing), the run fails.
    CHECK_THROWS_WITH(run(test_spec("drained", 999), sample_hooks()),
                      Catch::Contains("sample.id") && Catch::Contains("999"));
    // A target porosity no random packing of spheres can reach.
    auto g = generation(0.15, 0);
    g["equilibrium"] = {{"max_steps", 200000}};
    CHECK_THROWS_AS(run(g), JobError);
}

TEST_CASE("at rest, one deep contact among shallow ones goes on and a deep network stops",
          "[jobs][spec]") {
    // The two cases measured on 2026-12-22 (runner.hpp): one draw of the paper's drained test
    // at 500 kPa, 10 000 spheres, and the stability study's consolidation to 20 MPa.
    vsl::DeepestContact one_deep;
    one_deep.overlap_ratio = 0.252;
    one_deep.mean_overlap_ratio = 0.0123;
    one_deep.touching = 14370;
    one_deep.beyond = 1;
    CHECK_FALSE(contacts_too_soft(one_deep));
    vsl::DeepestContact deep_network = one_deep;
    deep_network.overlap_ratio = 0.265;
    deep_network.mean_overlap_ratio = 0.0891;
    CHECK(contacts_too_soft(deep_network));
    // A sphere half inside another stops the job whatever the rest of the network does.
    one_deep.overlap_ratio = 0.51;
    CHECK(contacts_too_soft(one_deep));
}

TEST_CASE("a contact past 0.25 R_mean while the network moves is a divergence, with the remedy",
          "[jobs][spec]") {
    // Contacts 250 times softer than Table 1's, consolidated to 300 kPa at I = 0.05: the
    // deepest overlap passes 0.25 R_mean while the spheres still move (kinetic energy above 1 %
    // of the elastic). At rest the watchdog names the deepest contact instead (deepest_contact,
    // tests/engine/test_contact_law.cpp) and says that a slower loading would not help; here it
    // must say that one would.
    auto g = generation(0.37, 0, 300, 300);
    g["contact"] = {{"Ec_MPa", 2}};
    g["numerics"]["inertial_number"] = 0.05;
    CHECK_THROWS_WITH(run(g), Catch::Contains("diverged") && Catch::Contains("in motion") &&
                                  Catch::Contains("numerics.inertial_number"));
}
