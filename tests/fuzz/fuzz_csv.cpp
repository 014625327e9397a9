// libFuzzer target: the reference CSV parser. Any input gives problems, or columns that are
// named, distinct and of equal length that write back (format_csv) and parse again to the same
// bits; nothing may crash or trip the sanitizer.
#include "analysis/reference_csv.hpp"

#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <set>

namespace {

bool same_bits(double a, double b) {
    if (std::isnan(a) && std::isnan(b)) return true;
    return std::memcmp(&a, &b, sizeof a) == 0;
}

} // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    const std::string_view text(reinterpret_cast<const char*>(data), size);
    std::vector<vsl::jobs::Problem> problems;
    const auto csv = vsl::analysis::parse_reference_csv(text, problems);
    if (problems.size() > vsl::analysis::max_csv_problems + 1) std::abort();
    if (!problems.empty()) return 0;
    if (csv.columns.empty() || csv.columns.size() != csv.data.size() ||
        csv.units.size() != csv.columns.size())
        std::abort();
    std::set<std::string> names;
    for (const auto& c : csv.columns)
        if (c.empty() || !names.insert(c).second) std::abort();
    for (const auto& col : csv.data)
        if (col.size() != csv.data[0].size() || col.empty()) std::abort();

    // Round trip: what we write, we read back bit for bit (names without separators/quotes).
    for (const auto& c : csv.columns)
        if (c.find_first_of(",;\t\"[]#") != std::string::npos) return 0;
    for (const auto& u : csv.units)
        if (u.find_first_of(",;\t\"[]") != std::string::npos) return 0;
    if (csv.columns.front().front() == '#') return 0;
    // A leading byte-order mark is stripped by design, so a first name that starts with one
    // (possible inside quotes) cannot round-trip.
    if (csv.columns.front().rfind("\xEF\xBB\xBF", 0) == 0) return 0;
    const std::string written = vsl::analysis::format_csv(csv.columns, csv.data, csv.units);
    std::vector<vsl::jobs::Problem> again;
    const auto back = vsl::analysis::parse_reference_csv(written, again);
    if (!again.empty() || back.columns != csv.columns || back.units != csv.units) std::abort();
    for (std::size_t c = 0; c < csv.data.size(); ++c)
        for (std::size_t r = 0; r < csv.data[c].size(); ++r)
            if (!same_bits(back.data[c][r], csv.data[c][r])) std::abort();
    return 0;
}
