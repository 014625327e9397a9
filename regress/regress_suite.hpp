#pragma once
// The on-disk form of a regression suite (`vsl regress SUITE_DIR`):
//   SUITE_DIR/<scene>.json            a job spec of any kind, its sample inline
//   SUITE_DIR/baselines/<scene>.json  the expected values, each with its tolerance
//   SUITE_DIR/tolerances.json         optional rules for new baselines, before the built-in ones
// Reading any of them checks every field and throws SuiteError naming the file and the field.
#include "jobs/spec_reader.hpp"

#include <nlohmann/json.hpp>

#include <filesystem>
#include <map>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

namespace vsl::regress {

/// A suite that cannot be run as it stands (bad file, missing baseline); exit status 2.
struct SuiteError : std::runtime_error {
    using std::runtime_error::runtime_error;
};

/// How far a value may move: |now - baseline| <= max(abs, rel |baseline|, rel_range * range),
/// where range is max - min of the baseline curve (zero for summary values). All zero: exact.
struct Tolerance {
    double abs = 0;
    double rel = 0;
    double rel_range = 0;

    double allowed(double baseline, double range) const;
};

/// Which flattened summary keys are compared, and how closely. `match` is a glob ('*' matches
/// any run of characters, dots included); the first rule that matches a key (of a scene of
/// `kind`, when a kind is given) decides.
struct SummaryRule {
    std::string match;
    bool ignore = false;
    Tolerance tolerance;
    std::string kind; ///< empty: every job kind
};

/// Curves y(x) of one series of a job kind, resampled at `points` evenly spaced x values over
/// the baseline run's x range (x must be monotonic along the series).
struct CurveRule {
    std::string series = "main";
    std::string x;
    std::vector<std::string> y;
    int points = 20;
    Tolerance tolerance;
};

struct Rules {
    std::vector<SummaryRule> summary;
    std::map<std::string, std::vector<CurveRule>> curves; ///< by job kind
};

/// The built-in rules: chosen above the numerical noise of the suite's scenes and below the
/// change a 5 % contact-parameter change makes (README, "Regression suites").
Rules default_rules();

/// tolerances.json: {"summary": [rules], "curves": {"kind": [rules]}}. Its summary rules come
/// before the built-in ones; its curves replace the built-in ones of the kinds it names.
Rules read_rules(const nlohmann::json& j, const Rules& defaults, std::vector<jobs::Problem>& out);

/// The first summary rule matching `key` of a `kind` job, or nullptr.
const SummaryRule* rule_for(const Rules& rules, const std::string& kind, const std::string& key);

bool glob_match(const std::string& pattern, const std::string& text);

struct SummaryEntry {
    nlohmann::json value; ///< a number, bool, string or null
    Tolerance tolerance;  ///< numbers only
};

struct CurveEntry {
    std::string series, x, y;
    Tolerance tolerance;
    std::vector<double> at;     ///< x values of the grid
    std::vector<double> values; ///< y at each grid point
};

/// What one scene is expected to produce.
struct Baseline {
    std::string kind;
    std::map<std::string, SummaryEntry> summary; ///< flattened (dotted) summary keys
    std::vector<CurveEntry> curves;
};

nlohmann::ordered_json to_json(const Baseline& b);
Baseline read_baseline(const nlohmann::json& j, std::vector<jobs::Problem>& out);

struct Scene {
    std::string name; ///< the spec file's stem
    std::filesystem::path spec_file, baseline_file;
    nlohmann::json spec;
    std::string kind;
};

struct Suite {
    std::filesystem::path dir;
    Rules rules;
    std::vector<Scene> scenes; ///< sorted by name
};

/// Reads the suite's scene specs (each validated as a job spec with an inline sample) and its
/// tolerances.json. `only` (if not empty) keeps the scenes named there, each of which must exist.
Suite load_suite(const std::filesystem::path& dir, const std::vector<std::string>& only = {});

/// Reads a scene's baseline; throws SuiteError when it is missing (suggesting --update) or bad.
Baseline load_baseline(const Scene& scene);

/// The baseline that --update starts from (its tolerances and curves are kept): none when it
/// is absent or was made for another job kind; throws SuiteError when it cannot be read.
std::optional<Baseline> previous_baseline(const Scene& scene);

/// Writes the baseline (creating baselines/), one value per line for readable diffs.
void save_baseline(const Scene& scene, const Baseline& b);

} // namespace vsl::regress
