#include "apps/vsl/args.hpp"

#include "jobs/json_text.hpp"

#include <cstdio>
#include <ctime>
#include <fstream>
#include <sstream>
#include <thread>

namespace vsl::cli {

using nlohmann::json;

Args parse_args(int argc, char** argv, int first, const std::set<std::string>& valued,
                const std::set<std::string>& flag_names) {
    Args a;
    for (int i = first; i < argc; ++i) {
        std::string s = argv[i];
        if (s.rfind("--", 0) != 0 || s == "--") {
            a.positional.push_back(s);
            continue;
        }
        std::string key = s.substr(2), value;
        const auto eq = key.find('=');
        const bool inline_value = eq != std::string::npos;
        if (inline_value) {
            value = key.substr(eq + 1);
            key = key.substr(0, eq);
        }
        if (flag_names.count(key)) {
            if (inline_value) throw UsageError("--" + key + " takes no value");
            a.flags.insert(key);
        } else if (valued.count(key)) {
            if (!inline_value) {
                if (i + 1 >= argc) throw UsageError("--" + key + " needs a value");
                value = argv[++i];
            }
            a.options[key] = value;
        } else {
            throw UsageError("unknown option --" + key);
        }
    }
    return a;
}

int int_option(const Args& a, const std::string& key, int def, int lo, int hi) {
    if (!a.options.count(key)) return def;
    const std::string& v = a.options.at(key);
    try {
        std::size_t used = 0;
        const int i = std::stoi(v, &used);
        if (used != v.size() || i < lo || i > hi) throw std::out_of_range(v);
        return i;
    } catch (const std::exception&) {
        throw UsageError("--" + key + " must be an integer in [" + std::to_string(lo) + ", " +
                         std::to_string(hi) + "], not '" + v + "'");
    }
}

int progress_ms(const Args& a) {
    return int_option(a, "progress-ms", 1000, 10, 3600000);
}

std::string read_file(const std::string& path) {
    std::ifstream in(path, std::ios::binary);
    if (!in) throw UsageError("cannot read " + path);
    std::ostringstream s;
    s << in.rdbuf();
    return s.str();
}

void write_text(const std::string& path, const std::string& text) {
    std::ofstream out(path);
    out << text;
    if (!out) throw std::runtime_error("cannot write " + path);
}

void print_problems(const std::string& what, const std::vector<Problem>& problems) {
    std::fprintf(stderr, "vsl: %s has %zu problem%s:\n", what.c_str(), problems.size(),
                 problems.size() == 1 ? "" : "s");
    for (const auto& p : problems)
        std::fprintf(stderr, "  %s: %s\n", p.field.empty() ? "(spec)" : p.field.c_str(),
                     p.message.c_str());
}

std::optional<json> read_spec_file(const std::string& path) {
    const std::string text = read_file(path);
    try {
        return jobs::parse_json_text(text);
    } catch (const jobs::JsonTextError& e) {
        print_problems(path, {{"", std::string("not JSON: ") + e.what()}});
        return std::nullopt;
    }
}

std::string iso_time(std::int64_t ms) {
    const std::time_t t = static_cast<std::time_t>(ms / 1000);
    std::tm tm{};
    ::gmtime_r(&t, &tm);
    char buf[40];
    std::strftime(buf, sizeof buf, "%Y-%m-%dT%H:%M:%SZ", &tm);
    return buf;
}

int cores() {
    return static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
}

} // namespace vsl::cli
