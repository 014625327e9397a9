#pragma once
// `vsl regress SUITE_DIR`: runs every scene of a suite here (no database), compares each with
// its baseline, prints one verdict line per scene and a table of every quantity beyond its
// tolerance. `--update` records the baselines instead. The suite's format: regress_suite.hpp.
#include "regress/regress_compare.hpp"

#include <cstdio>
#include <filesystem>
#include <string>
#include <vector>

namespace vsl::regress {

struct RegressOptions {
    std::filesystem::path suite_dir;
    bool update = false;
    std::vector<std::string> only; ///< scene names; empty: all
    int threads = 1;         ///< numerics.threads of every scene (results do not depend on it)
    std::string report_file; ///< if set, every check of every scene as JSON
};

/// What came of one scene.
struct SceneResult {
    std::string scene;
    std::vector<Check> checks;
    std::string error; ///< the job failed: its reason
    double wall_s = 0;

    std::size_t failures() const;
    bool pass() const { return error.empty() && failures() == 0; }
};

/// The spec with numerics.threads set to `threads` for the test and its inline sample.
nlohmann::json with_threads(nlohmann::json spec, int threads);

/// The table of every failed check: scene, quantity, baseline, now, diff, tolerance.
std::string difference_table(const std::vector<SceneResult>& results);

/// Runs the suite. Exit status: 0 every scene within tolerance (or baselines updated), 1 drift
/// or a failed job, 2 a suite error (bad file, missing baseline). Writes to `out`, and the
/// reason of a suite error to `err`.
int run_regress(const RegressOptions& options, std::FILE* out, std::FILE* err);

} // namespace vsl::regress
