#pragma once
// The command line's shared pieces: --key value / --key=value arguments, the usage error that
// prints the usage text, and the small file and text helpers several commands use.
#include "jobs/spec_reader.hpp"

#include <nlohmann/json.hpp>

#include <cstdint>
#include <map>
#include <optional>
#include <set>
#include <stdexcept>
#include <string>
#include <vector>

namespace vsl::cli {

using jobs::Problem;

/// --key value / --key=value options and positional arguments.
struct Args {
    std::vector<std::string> positional;
    std::map<std::string, std::string> options;
    std::set<std::string> flags;

    std::string get(const std::string& key, const std::string& def) const {
        auto it = options.find(key);
        return it == options.end() ? def : it->second;
    }
    bool has(const std::string& key) const { return options.count(key) || flags.count(key); }
};

struct UsageError : std::runtime_error {
    using std::runtime_error::runtime_error;
};

/// Splits argv[first..] into positional arguments, options that take a value (`valued`) and
/// flags; UsageError on anything else.
Args parse_args(int argc, char** argv, int first, const std::set<std::string>& valued,
                const std::set<std::string>& flag_names);

/// An integer option in [lo, hi], `def` when absent; UsageError otherwise.
int int_option(const Args& a, const std::string& key, int def, int lo, int hi);

/// How often a worker writes a running job's progress to the store (--progress-ms): each write
/// is a transaction that other writers wait for, so more than one per 10 ms only costs.
int progress_ms(const Args& a);

std::string read_file(const std::string& path);
void write_text(const std::string& path, const std::string& text);
void print_problems(const std::string& what, const std::vector<Problem>& problems);

/// Parses a spec file; prints and returns nullopt on invalid JSON.
std::optional<nlohmann::json> read_spec_file(const std::string& path);

std::string iso_time(std::int64_t ms);

/// The hardware threads, at least 1: the default number of workers.
int cores();

} // namespace vsl::cli
