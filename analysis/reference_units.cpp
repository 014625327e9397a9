#include "analysis/reference_units.hpp"

#include <cmath>
#include <optional>

namespace vsl::analysis {

namespace {

struct Quantity {
    const char* stored;  ///< the series' unit
    const char* allowed; ///< for the problem's message
    std::optional<double> (*factor)(const std::string& unit);
};

std::optional<double> strain_factor(const std::string& u) {
    if (u.empty() || u == "-" || u == "1" || u == "fraction") return 1.0;
    if (u == "%") return 0.01;
    if (u == "‰" || u == "permil") return 0.001;
    return std::nullopt;
}

std::optional<double> stress_factor(const std::string& u) {
    if (u.empty() || u == "kPa") return 1.0;
    if (u == "Pa") return 1e-3;
    if (u == "MPa") return 1e3;
    if (u == "GPa") return 1e6;
    return std::nullopt;
}

constexpr Quantity strain{"-", "%, ‰, - or fraction", strain_factor};
constexpr Quantity stress{"kPa", "Pa, kPa, MPa or GPa", stress_factor};

const Quantity* quantity_of(const std::string& name) {
    if (name.rfind("eps", 0) == 0) return &strain;
    const std::string kpa = "_kPa";
    if (name.size() > kpa.size() && name.compare(name.size() - kpa.size(), kpa.size(), kpa) == 0)
        return &stress;
    return nullptr;
}

} // namespace

std::vector<UnitConversion> to_series_units(ReferenceCsv& csv,
                                            std::vector<jobs::Problem>& problems) {
    std::vector<UnitConversion> done;
    for (std::size_t c = 0; c < csv.columns.size(); ++c) {
        const Quantity* q = quantity_of(csv.columns[c]);
        if (!q) continue;
        const std::string given = csv.units[c];
        const auto f = q->factor(given);
        if (!f) {
            problems.push_back({"header", "column " + csv.columns[c] + ": '" + given +
                                              "' is not a unit of it (give " + q->allowed + ")"});
            continue;
        }
        csv.units[c] = q->stored;
        if (*f == 1.0) continue;
        for (double& v : csv.data[c]) v *= *f; // NaN (a missing value) stays NaN
        done.push_back({csv.columns[c], given, q->stored, *f});
    }
    return done;
}

} // namespace vsl::analysis
