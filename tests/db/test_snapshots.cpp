// The snapshots of a test's sample: stored by (job, record), replaced rather than doubled when a
// resumed job takes one again, kept when the job ends, refused once it has ended.
#include "db/store.hpp"
#include "temp_db.hpp"

#include <catch2/catch.hpp>

using namespace vsl::db;

namespace {

NewSnapshot snapshot(std::int64_t record, double strain, const Blob& data, bool end = false) {
    return {record, strain, 10 * strain, end, std::span<const std::uint8_t>(data)};
}

} // namespace

TEST_CASE("snapshots are stored by record, replaced on a second write, and outlive the job",
          "[db][snapshots]") {
    test::TempDb tmp;
    Store store(tmp.path());
    const auto id = store.insert_job({.kind = "drained"});
    const Blob a{1, 2, 3}, b{4, 5, 6, 7}, c{8};
    CHECK_FALSE(store.put_snapshot(id, snapshot(0, 0, a))); // queued: not running yet
    REQUIRE(store.claim_next_job("w"));
    REQUIRE(store.put_snapshot(id, snapshot(12, 0.01, b)));
    REQUIRE(store.put_snapshot(id, snapshot(0, 0, a)));
    // a resumed attempt takes record 12 again: one row, the later bytes
    REQUIRE(store.put_snapshot(id, snapshot(12, 0.01, c)));
    REQUIRE(store.put_snapshot(id, snapshot(30, 0.02, b, true)));
    const auto list = store.list_snapshots(id);
    REQUIRE(list.size() == 3);
    CHECK(list[0].record == 0);
    CHECK(list[1].record == 12);
    CHECK(list[1].bytes == 1);
    CHECK(list[1].axial_strain == 0.01);
    CHECK(list[1].time_s == 0.1);
    CHECK_FALSE(list[1].end);
    CHECK(list[2].end);
    CHECK(store.get_snapshot(id, 12)->data == c);
    CHECK_FALSE(store.get_snapshot(id, 13));
    CHECK(store.get_job(id)->snapshots == 3);
    REQUIRE(store.finish_job(id, "{}"));
    // the checkpoint goes with the end of the job, the snapshots stay; none is written after
    CHECK(store.list_snapshots(id).size() == 3);
    CHECK_FALSE(store.put_snapshot(id, snapshot(31, 0.03, a)));
    CHECK_FALSE(store.put_snapshot(id + 1, snapshot(0, 0, a))); // no such job
    CHECK(store.list_jobs()[0].snapshots == 3);
    CHECK(store.list_snapshots(id + 1).empty());
}
