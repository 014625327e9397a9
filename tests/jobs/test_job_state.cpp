// The job checkpoint: the typed protocol variables round-trip, and checkpoints written before
// them (format 1: a name -> double map) load into the same fields, or are refused by name.
#include "fixtures.hpp"

#include "engine/byte_stream.hpp"
#include "jobs/job_state.hpp"

#include <cstdint>
#include <map>
#include <type_traits>

using namespace vsl::jobs;
using namespace vsl::jobs::test;

namespace {

template <class T>
struct is_opt : std::false_type {};
template <class T>
struct is_opt<std::optional<T>> : std::true_type {};

/// A format-1 checkpoint, as the runner wrote it before the typed variables.
std::string format1(int phase, const std::map<std::string, double>& v, const JobState& rest) {
    vsl::ByteWriter w;
    w.put<std::uint64_t>(0x31'5453'424a'4c53ULL);
    w.put<std::int32_t>(phase);
    w.put<std::uint64_t>(v.size());
    for (const auto& [k, x] : v) {
        w.put_string(k);
        w.put(x);
    }
    w.put<std::uint64_t>(rest.series.size());
    for (const auto& t : rest.series) {
        w.put_string(t.name);
        w.put<std::uint64_t>(t.columns.size());
        for (std::size_t c = 0; c < t.columns.size(); ++c) {
            w.put_string(t.columns[c]);
            w.put_vector(t.data[c]);
        }
    }
    w.put_string(rest.summary.dump());
    w.put<std::uint8_t>(rest.scene ? 1 : 0);
    if (rest.scene) w.put_string(vsl::save_checkpoint(*rest.scene));
    w.put<std::uint8_t>(rest.sample ? 1 : 0);
    if (rest.sample) {
        w.put_string(rest.sample->state);
        w.put_string(rest.sample->meta.dump());
    }
    return w.take();
}

/// The map the old runner would hold for these variables: every set variable by its name.
std::map<std::string, double> as_map(const ProtocolVars& vars) {
    std::map<std::string, double> m;
    for_each_var(vars, [&](const char* name, const auto& x) {
        using T = std::remove_cvref_t<decltype(x)>;
        if constexpr (is_opt<T>::value) {
            if (x) m[name] = static_cast<double>(*x);
        } else {
            m[name] = static_cast<double>(x);
        }
    });
    return m;
}

} // namespace

TEST_CASE("a checkpoint round-trips the typed state", "[jobs][checkpoint]") {
    JobState s;
    s.phase = 14;
    double next = 0.125;
    for_each_var(s.vars, [&](const char*, auto& x) {
        using T = std::remove_cvref_t<decltype(x)>;
        next += 1.5;
        if constexpr (is_opt<T>::value)
            x = static_cast<typename T::value_type>(next);
        else
            x = static_cast<T>(next);
    });
    s.vars.q_constant.q_prev.reset(); // an unset optional stays unset
    s.series.emplace_back("main", std::vector<std::string>{"a", "b"});
    s.series.back().add({1.0 / 3, -2e-300});
    s.summary["x"] = 0.1;
    const JobState r = load_job_state(save_job_state(s));
    CHECK(r.phase == s.phase);
    CHECK(r.vars == s.vars);
    CHECK(!r.vars.q_constant.q_prev);
    REQUIRE(r.series.size() == 1);
    CHECK(r.series[0].columns == s.series[0].columns);
    CHECK(r.series[0].data == s.series[0].data);
    CHECK(r.summary == s.summary);
    CHECK(!r.scene);
    CHECK(!r.sample);
}

TEST_CASE("an old-format checkpoint loads its map into the fields by name", "[jobs][checkpoint]") {
    JobState rest;
    rest.summary["p0_kPa"] = 300;
    const std::map<std::string, double> old = {
        {"p0", 3e5},        {"rate", 0.5},         {"turn", 2},           {"half_cycles", 5},
        {"q_prev", 1234.5}, {"step3_budget", 9e6}, {"max_p_error", 0.01}, {"energy_chunks", 40}};
    const JobState s = load_job_state(format1(13, old, rest));
    CHECK(s.phase == 13);
    CHECK(s.vars.test.p0 == 3e5);
    CHECK(s.vars.rate == 0.5);
    CHECK(s.vars.proportional.turn == 2);
    CHECK(s.vars.cyclic.half_cycles == 5);
    CHECK(s.vars.q_constant.q_prev == 1234.5);
    CHECK(s.vars.generation.consolidation_budget == 9000000);
    CHECK(s.vars.errors.max_p_error == 0.01);
    CHECK(s.vars.energy.chunks == 40);
    // absent keys: what the old map read for them
    CHECK(s.vars.test.v0 == 1);
    CHECK(s.vars.test.last_chunk_steps == 50);
    CHECK(!s.vars.errors.max_volume_change);
    CHECK(!s.vars.energy.elastic_ref);
    CHECK(!s.vars.test.sample_p0);
    CHECK(s.summary == rest.summary);
}

TEST_CASE("an old-format checkpoint with an unknown or non-count value is refused by name",
          "[jobs][checkpoint]") {
    JobState rest;
    CHECK_THROWS_WITH(load_job_state(format1(13, {{"p0", 1}, {"p_0", 2}}, rest)),
                      Catch::Contains("unknown variable p_0"));
    CHECK_THROWS_WITH(load_job_state(format1(13, {{"turn", 1.5}}, rest)),
                      Catch::Contains("variable turn holds 1.5"));
}

TEST_CASE("a job resumed from an old-format checkpoint gives a bit-identical result",
          "[jobs][checkpoint]") {
    auto spec = test_spec("q_constant", 2);
    spec["q_kPa"] = 54;
    spec["stress_rate_kPa_s"] = -200000;
    spec["numerics"]["checkpoint_every_s"] = 0.01;
    std::vector<std::string> checkpoints;
    JobHooks hooks = sample_hooks();
    hooks.checkpoint = [&](const std::string& c) { checkpoints.push_back(c); };
    const JobOutput full = run(spec, hooks);
    REQUIRE(checkpoints.size() >= 2);
    const JobState mid = load_job_state(checkpoints[checkpoints.size() / 2]);
    const std::string old = format1(mid.phase, as_map(mid.vars), mid);
    const JobOutput resumed = run_job(parse_ok(spec), sample_hooks(), &old);
    const Series& a = main_series(full);
    const Series& b = main_series(resumed);
    REQUIRE(a.rows() == b.rows());
    CHECK(a.data == b.data);
    CHECK(full.summary == resumed.summary);
}
