#include "db/store.hpp"
#include "temp_db.hpp"

#include <catch2/catch.hpp>

#include <bit>
#include <chrono>
#include <cmath>
#include <limits>
#include <stdexcept>

using namespace vsl::db;

namespace {
/// Column c, row r -> a distinct, non-trivial value.
double value(std::size_t c, std::size_t r) {
    return std::sin(double(r) * 0.001 + double(c)) * 1e3;
}

Columns make_columns(std::size_t n_columns, std::size_t rows, std::size_t first_row = 0) {
    Columns data(n_columns, std::vector<double>(rows));
    for (std::size_t c = 0; c < n_columns; ++c) {
        for (std::size_t r = 0; r < rows; ++r) data[c][r] = value(c, first_row + r);
    }
    return data;
}

std::vector<double> expected(std::size_t c, std::size_t begin, std::size_t end,
                             std::size_t stride) {
    std::vector<double> out;
    for (std::size_t r = begin; r < end; r += stride) out.push_back(value(c, r));
    return out;
}
} // namespace

TEST_CASE("series round trip: 100 000 rows, ranges, column subset, stride", "[db][series]") {
    test::TempDb tmp;
    Store store(tmp.path());
    const auto job = store.insert_job({.kind = "triaxial"});
    const std::vector<std::string> names{"eps_a", "q", "p", "e"};
    const std::size_t rows = 100'000;
    const Columns data = make_columns(names.size(), rows);

    const auto t0 = std::chrono::steady_clock::now();
    store.write_series(job, "main", names, data);
    const auto t1 = std::chrono::steady_clock::now();
    auto all = store.read_series(job, "main");
    const auto t2 = std::chrono::steady_clock::now();
    REQUIRE(all);
    CHECK(all->columns == names);
    CHECK(all->data == data); // bit-exact doubles
    // 100 000 rows x 4 columns should take milliseconds, not seconds.
    CHECK(std::chrono::duration<double>(t1 - t0).count() < 2.0);
    CHECK(std::chrono::duration<double>(t2 - t1).count() < 1.0);

    auto info = store.series_info(job);
    REQUIRE(info.size() == 1);
    CHECK(info[0].name == "main");
    CHECK(info[0].columns == names);
    CHECK(info[0].rows == std::int64_t(rows));

    // Subset in another order, ranges across chunk borders, strides.
    const std::size_t cr = Store::series_chunk_rows;
    struct Case {
        std::size_t begin, end, stride;
    };
    for (const Case k :
         {Case{0, rows, 1}, Case{0, 10, 1}, Case{cr - 3, cr + 3, 1}, Case{cr, 2 * cr, 1},
          Case{5, rows, 7}, Case{cr - 1, 5 * cr + 17, cr}, Case{12'345, 67'890, 100},
          Case{rows - 1, rows, 1}, Case{0, rows, rows}, Case{3, rows, 3 * cr + 1}, Case{0, 1, 5}}) {
        INFO("begin " << k.begin << " end " << k.end << " stride " << k.stride);
        auto part = store.read_series(job, "main", {"e", "eps_a"}, k.begin, k.end, k.stride);
        REQUIRE(part);
        CHECK(part->columns == std::vector<std::string>{"e", "eps_a"});
        CHECK(part->data[0] == expected(3, k.begin, k.end, k.stride));
        CHECK(part->data[1] == expected(0, k.begin, k.end, k.stride));
    }
    // end past the rows is clamped; an empty range gives empty columns.
    CHECK(store.read_series(job, "main", {"q"}, rows - 2, rows + 100)->data[0].size() == 2);
    CHECK(store.read_series(job, "main", {"q"}, 50, 50)->data[0].empty());
    CHECK(store.read_series(job, "main", {"q"}, rows + 5)->data[0].empty());
    // A thousand-point preview of the whole curve.
    CHECK(store.read_series(job, "main", {"q"}, 0, Store::npos, rows / 1000)->data[0].size() ==
          1000);

    CHECK_FALSE(store.read_series(job, "cycles"));
    CHECK_FALSE(store.read_series(job + 1, "main"));
    CHECK_THROWS_AS(store.read_series(job, "main", {"nope"}), std::invalid_argument);
    CHECK_THROWS_AS(store.read_series(job, "main", {}, 0, 10, 0), std::invalid_argument);
    CHECK(store.integrity_check() == "ok");
}

TEST_CASE("series values are stored bit-exactly", "[db][series]") {
    test::TempDb tmp;
    Store store(tmp.path());
    const auto job = store.insert_job({.kind = "k"});
    const std::vector<double> special{0.0,
                                      -0.0,
                                      std::numeric_limits<double>::quiet_NaN(),
                                      std::numeric_limits<double>::infinity(),
                                      -std::numeric_limits<double>::infinity(),
                                      std::numeric_limits<double>::denorm_min(),
                                      std::numeric_limits<double>::max(),
                                      0.1 + 0.2};
    store.write_series(job, "s", {"v"}, {special});
    const auto back = store.read_series(job, "s")->data[0];
    REQUIRE(back.size() == special.size());
    for (std::size_t i = 0; i < special.size(); ++i) {
        CHECK(std::bit_cast<std::uint64_t>(back[i]) == std::bit_cast<std::uint64_t>(special[i]));
    }
    // Little-endian float64 on disk.
    Statement st = store.connection().prepare("SELECT data FROM series_chunks");
    REQUIRE(st.step());
    const Blob bytes = st.column_blob(0);
    REQUIRE(bytes.size() == 8 * special.size());
    const std::uint64_t bits = std::bit_cast<std::uint64_t>(0.1 + 0.2);
    for (int b = 0; b < 8; ++b) CHECK(bytes[56 + b] == ((bits >> (8 * b)) & 0xff));
}

TEST_CASE("append_series adds rows, also into a partial last chunk", "[db][series]") {
    test::TempDb tmp;
    Store store(tmp.path());
    const auto job = store.insert_job({.kind = "k"});
    const std::vector<std::string> names{"t", "x"};
    const std::size_t cr = Store::series_chunk_rows;
    // Uneven pieces: 10, a chunk and a bit, exactly up to a border, zero, then many.
    std::size_t rows = 0;
    for (std::size_t piece :
         {std::size_t(10), cr + 5, 2 * cr - (cr + 15), std::size_t(0), std::size_t(3 * cr + 1)}) {
        store.append_series(job, "cycles", names, make_columns(2, piece, rows));
        rows += piece;
        CHECK(store.series_info(job).at(0).rows == std::int64_t(rows));
    }
    const auto all = store.read_series(job, "cycles");
    REQUIRE(all);
    CHECK(all->data == make_columns(2, rows));
    CHECK_THROWS_AS(store.append_series(job, "cycles", {"x", "t"}, make_columns(2, 1)),
                    std::invalid_argument);
    CHECK(store.series_info(job).at(0).rows == std::int64_t(rows)); // unchanged
}

TEST_CASE("write_series replaces a series, several series per job", "[db][series]") {
    test::TempDb tmp;
    Store store(tmp.path());
    const auto job = store.insert_job({.kind = "k"});
    store.write_series(job, "main", {"a", "b"}, make_columns(2, 20'000));
    store.write_series(job, "cycles", {"n"}, {{1, 2, 3}});
    store.write_series(job, "main", {"c"}, {{7, 8}});
    auto info = store.series_info(job);
    REQUIRE(info.size() == 2);
    CHECK(info[0].name == "cycles");
    CHECK(info[1].name == "main");
    CHECK(info[1].columns == std::vector<std::string>{"c"});
    CHECK(info[1].rows == 2);
    CHECK(store.read_series(job, "main")->data == Columns{{7, 8}});
    CHECK(store.read_series(job, "cycles")->data == Columns{{1, 2, 3}});
    Statement st = store.connection().prepare("SELECT count(*) FROM series_chunks");
    REQUIRE(st.step());
    CHECK(st.column<int>(0) == 2); // the old chunks are gone
    store.write_series(job, "empty", {"z"}, {{}});
    CHECK(store.read_series(job, "empty")->data == Columns{{}});

    // Malformed input is refused before anything is written.
    CHECK_THROWS_AS(store.write_series(job, "bad", {"a", "b"}, {{1, 2}, {3}}),
                    std::invalid_argument);
    CHECK_THROWS_AS(store.write_series(job, "bad", {"a", "a"}, {{1}, {2}}), std::invalid_argument);
    CHECK_THROWS_AS(store.write_series(job, "bad", {"a"}, {{1}, {2}}), std::invalid_argument);
    CHECK_THROWS_AS(store.write_series(job, "bad", {}, {}), std::invalid_argument);
    CHECK_THROWS(store.write_series(job + 100, "main", {"a"}, {{1}})); // unknown job: FK
    CHECK(store.series_info(job).size() == 3);
}
