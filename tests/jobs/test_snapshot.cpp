// A test's snapshots (jobs/snapshot.hpp, ElementTest): the spec field, the compact encoding, the
// displacement across the periodic boundary, and the schedule a resumed job keeps.
#include "fixtures.hpp"

#include "jobs/snapshot.hpp"

#include <map>

using namespace vsl;
using namespace vsl::jobs;
using namespace vsl::jobs::test;

namespace {

/// The snapshots a run hands its hook, by record.
std::map<std::int64_t, SnapshotOutput>
run_collecting(const nlohmann::json& spec, const std::string* resume = nullptr,
               std::vector<std::string>* checkpoints = nullptr) {
    std::map<std::int64_t, SnapshotOutput> got;
    JobHooks hooks = sample_hooks();
    hooks.snapshot = [&](const SnapshotOutput& s) {
        CHECK(got.count(s.record) == 0); // one run takes each once
        got[s.record] = s;
    };
    if (checkpoints) hooks.checkpoint = [&](const std::string& c) { checkpoints->push_back(c); };
    run_job(parse_ok(spec), hooks, resume);
    return got;
}

} // namespace

TEST_CASE("the snapshots field: 0 to max_snapshots, named in the problem", "[jobs][snapshot]") {
    auto spec = test_spec("drained", 1);
    CHECK_FALSE(parse_ok(spec).test->snapshots); // unset: the executor's default
    CHECK(canonical_spec(parse_ok(spec)).contains("snapshots") == false);
    spec["snapshots"] = 0;
    CHECK(*parse_ok(spec).test->snapshots == 0);
    CHECK(canonical_spec(parse_ok(spec))["snapshots"] == 0);
    for (const nlohmann::json& bad : {nlohmann::json(max_snapshots + 1), nlohmann::json(-1),
                                      nlohmann::json(2.5), nlohmann::json("five")}) {
        spec["snapshots"] = bad;
        const auto problems = validate_spec(spec);
        REQUIRE(problems.size() == 1);
        CHECK(problems[0].field == "snapshots");
        CHECK(problems[0].message.find("[0, " + std::to_string(max_snapshots) + "]") !=
              std::string::npos);
    }
}

TEST_CASE("a snapshot's compact bytes read back to the same spheres and contacts",
          "[jobs][snapshot]") {
    const SampleSnapshot s = snapshot_from_checkpoint(samples().at(1).state);
    REQUIRE(s.contacts.size() > 100);
    const std::string bytes = encode_snapshot(s);
    // far smaller than the engine checkpoint, and within the budget's estimate per sphere
    CHECK(bytes.size() < samples().at(1).state.size());
    CHECK(bytes.size() < s.radius.size() * snapshot_bytes_per_sphere);
    const SampleSnapshot back = decode_snapshot(bytes);
    CHECK(back.h == s.h);
    CHECK(back.time == s.time);
    CHECK(back.position == s.position);
    CHECK(back.radius == s.radius);
    CHECK(back.angvel == s.angvel);
    CHECK(back.coordination == s.coordination);
    CHECK(back.mean_stress_Pa == s.mean_stress_Pa);
    REQUIRE(back.contacts.size() == s.contacts.size());
    for (std::size_t k = 0; k < s.contacts.size(); ++k) {
        CHECK(back.contacts[k].force == s.contacts[k].force);
        CHECK(back.contacts[k].normal_force == s.contacts[k].normal_force);
    }
    CHECK_THROWS_AS(decode_snapshot(bytes.substr(0, bytes.size() - 1)), std::runtime_error);
    CHECK_THROWS_AS(decode_snapshot(samples().at(1).state), std::runtime_error);
}

TEST_CASE("the displacement since a first snapshot crosses the periodic boundary",
          "[jobs][snapshot]") {
    SampleSnapshot a, b;
    a.h = b.h = Mat3::Identity() * 1e-2;
    a.position = {Vec3(9.9e-3, 5e-3, 5e-3), Vec3(5e-3, 5e-3, 5e-3)};
    // the first sphere moved 0.2 mm along x, out through the face and back in at the other
    b.position = {Vec3(0.1e-3, 5e-3, 5e-3), Vec3(5e-3, 5e-3, 5e-3)};
    auto d = displacement_since(a, b);
    REQUIRE(d.size() == 2);
    CHECK((d[0] - Vec3(0.2e-3, 0, 0)).norm() < 1e-12);
    CHECK(d[1].norm() < 1e-15);
    // a cell compressed 10 % along x carries the sphere at x = L / 2 with it: -0.5 mm
    b.h(0, 0) = 0.9e-2;
    b.position = {Vec3(0.1e-3, 5e-3, 5e-3), Vec3(4.5e-3, 5e-3, 5e-3)};
    d = displacement_since(a, b);
    CHECK((d[1] - Vec3(-0.5e-3, 0, 0)).norm() < 1e-12);
    b.position.pop_back();
    CHECK(displacement_since(a, b).empty());
}

TEST_CASE("the size budget trims a large sample's snapshots, never below the end one",
          "[jobs][snapshot]") {
    CHECK(snapshots_within_budget(5, 1000) == 5);
    CHECK(snapshots_within_budget(50, 10000) == 50);
    const int large = snapshots_within_budget(50, 200000);
    CHECK(large < 50);
    CHECK(std::size_t(large + 2) * 200000 * snapshot_bytes_per_sphere <= snapshot_budget_bytes);
    CHECK(snapshots_within_budget(50, std::size_t(1) << 30) == 0);
}

TEST_CASE("a test stores its start, evenly along its loading and its end, and a resumed one "
          "takes again only those after its checkpoint, bit for bit",
          "[jobs][snapshot][checkpoint]") {
    auto spec = test_spec("drained", 1);
    spec["axial_strain_max"] = 0.01;
    spec["snapshots"] = 4;
    spec["numerics"]["checkpoint_every_s"] = 0.01;
    std::vector<std::string> checkpoints;
    const auto full = run_collecting(spec, nullptr, &checkpoints);
    // the start (record 0, before loading), 4 along (at 1/5 ... 4/5 of the way), the end
    REQUIRE(full.size() == 6);
    CHECK(full.begin()->first == 0);
    CHECK(std::abs(full.begin()->second.axial_strain) < 1e-12); // eps1 of the reference cell
    CHECK(full.rbegin()->second.end);
    CHECK(full.rbegin()->second.axial_strain >= 0.01);
    double last = -1;
    for (const auto& [record, s] : full) {
        CHECK(s.axial_strain > last);
        last = s.axial_strain;
        CHECK(s.end == (record == full.rbegin()->first));
        CHECK(decode_snapshot(s.bytes).radius.size() == 500);
    }
    REQUIRE(checkpoints.size() >= 2);
    const auto resumed = run_collecting(spec, &checkpoints[checkpoints.size() / 2]);
    REQUIRE_FALSE(resumed.empty());
    for (const auto& [record, s] : resumed) {
        REQUIRE(full.count(record) == 1);
        CHECK(full.at(record).bytes == s.bytes);
        CHECK(full.at(record).axial_strain == s.axial_strain);
    }
    // a store keyed by record after both runs holds exactly the uninterrupted run's snapshots
    std::map<std::int64_t, std::string> stored;
    for (const auto& run : {full, resumed})
        for (const auto& [record, s] : run) stored[record] = s.bytes;
    CHECK(stored.size() == full.size());

    spec["snapshots"] = 0;
    const auto end_only = run_collecting(spec);
    REQUIRE(end_only.size() == 1);
    CHECK(end_only.begin()->second.end);
    CHECK(end_only.begin()->second.bytes == full.rbegin()->second.bytes);
}
