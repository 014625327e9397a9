#pragma once
// Small samples (500 spheres, density-scaled generation) shared by the element-test tests, and a
// hook set that serves them as stored samples.
#include "engine/checkpoint.hpp"
#include "engine/packing_io.hpp"
#include "jobs/runner.hpp"

#include <catch2/catch.hpp>

#include <map>

namespace vsl::jobs::test {

inline nlohmann::json generation(double n_t, double adhesion_kpa, double p0_kpa = 300,
                                 int spheres = 500, int seed = 1) {
    return {{"kind", "generate"},
            {"spheres", spheres},
            {"seed", seed},
            {"target_porosity", n_t},
            {"adhesion_kPa", adhesion_kpa},
            {"p0_kPa", p0_kpa},
            {"numerics", {{"inertial_number", 0.01}, {"density_scale", 100}}}};
}

inline JobSpec parse_ok(const nlohmann::json& j) {
    std::vector<Problem> problems;
    JobSpec s = parse_spec(j, problems);
    for (const auto& p : problems) FAIL(p.field << ": " << p.message);
    return s;
}

inline JobOutput run(const nlohmann::json& j, const JobHooks& hooks = {}) {
    return run_job(parse_ok(j), hooks);
}

/// Stored samples by id: 1 = dense (n_t 0.37, no adhesion), 2 = loose (n_t 0.46, 3 MPa).
inline const std::map<std::int64_t, SampleOutput>& samples() {
    static const std::map<std::int64_t, SampleOutput> s = [] {
        std::map<std::int64_t, SampleOutput> m;
        m[1] = *run(generation(0.37, 0)).sample;
        m[2] = *run(generation(0.46, 3000)).sample;
        return m;
    }();
    return s;
}

inline JobHooks sample_hooks() {
    JobHooks h;
    h.load_sample = [](std::int64_t id) {
        const auto& s = samples();
        auto it = s.find(id);
        if (it == s.end()) throw std::out_of_range("no sample");
        return it->second;
    };
    return h;
}

/// An element test on stored sample `id` at a test-friendly loading rate.
inline nlohmann::json test_spec(const std::string& kind, std::int64_t id) {
    return {{"kind", kind},
            {"sample", {{"id", id}}},
            {"numerics", {{"inertial_number", 0.002}, {"records", 40}}}};
}

inline const Series& main_series(const JobOutput& o) {
    for (const auto& s : o.series)
        if (s.name == "main") return s;
    throw std::out_of_range("no main series");
}

} // namespace vsl::jobs::test
