#include "jobs/protocol_study.hpp"

#include <cmath>
#include <map>
#include <string>
#include <vector>

namespace vsl::jobs {

namespace {

using nlohmann::json;

/// Section 4.1's recipes as docs/replication makes them: n_t, sigma_A (kPa), the p0 the sample
/// is made at and the p0 of its undrained test (the loose one unloaded to 200 kPa, OCR 1.5).
struct Recipe {
    const char* name;
    double target_porosity, adhesion_kpa, made_at_kpa, test_kpa;
};
constexpr Recipe recipes[] = {{"dense", 0.37, 300, 350, 350}, {"loose", 0.46, 3000, 300, 200}};

/// One choice changed from the recipe: its label and the overrides of the row.
struct Variant {
    std::string label;
    json overrides;
};

std::vector<Variant> variants(bool reduced, const Recipe& r) {
    const std::string g = "sample.generate.";
    std::vector<Variant> v = {{"default", json::object()},
                              {"grading as number passing", {{g + "protocol.grading", "number"}}}};
    if (reduced) return v;
    v.push_back({"no rolling in steps 1-2", {{g + "protocol.rolling_in_steps_1_2", false}}});
    v.push_back({"step 3 at constant mu 0.35", {{g + "protocol.step3_constant_mu", 0.35}}});
    v.push_back({"step 3 at constant mu 0.5", {{g + "protocol.step3_constant_mu", 0.5}}});
    v.push_back({"adhesion ramp 5x slower", {{g + "protocol.adhesion_ramp_strain", 0.1}}});
    v.push_back(
        {"adhesion lost at the first slip", {{g + "protocol.adhesion_lost_at_first_slip", true}}});
    v.push_back({"generation at I = 0.003", {{g + "numerics.inertial_number", 0.003}}});
    // The two that moved the dense connectivity most, together.
    v.push_back({"number passing and I = 0.003",
                 {{g + "protocol.grading", "number"}, {g + "numerics.inertial_number", 0.003}}});
    if (r.made_at_kpa != r.test_kpa)
        v.push_back({"made at the test's p0", {{g + "p0_kPa", r.test_kpa}}});
    return v;
}

json base_spec(bool reduced, bool cyclic) {
    json spec = {{"sample",
                  {{"generate",
                    {{"spheres", reduced ? 300 : 2000},
                     // Generation is fast and density-scaled, as in the accuracy study's setups.
                     {"numerics", {{"inertial_number", 0.01}, {"density_scale", 100}}}}}}},
                 {"numerics", {{"records", 100}}}};
    if (cyclic) {
        // Fig. 15's middle amplitude, from the sample's p0; docs/liquefaction.md's 1000-sphere
        // default recipe liquefied there in 4 to 17.5 cycles.
        spec["kind"] = "cyclic_undrained";
        spec["cyclic_stress_ratio"] = 0.1;
        spec["max_cycles"] = reduced ? 10 : 60;
    } else {
        spec["kind"] = "undrained";
        spec["axial_strain_max"] = reduced ? 0.01 : 0.05;
    }
    return spec;
}

/// The measures of a run, by their column in the sweep's table, and their names here.
constexpr std::pair<const char*, const char*> measures[] = {
    {"sample.n0", "n0"},
    {"sample.z0", "z (2C/N)"},
    {"sample.zm0", "zm (Thornton)"},
    {"sample.microstructure.rattlers", "rattlers"},
    {"sample.microstructure.single_contact", "single contact"},
    {"sample.microstructure.strong_contacts", "strong contacts"},
    {"sample.microstructure.fabric_anisotropy", "fabric anisotropy"},
    {"q_peak_kPa", "q_peak kPa"},
    {"N_liq", "N_liq"},
};

std::string label_of(const std::string& recipe, const std::string& variant) {
    return recipe + " / " + variant;
}

} // namespace

json protocol_study_spec(bool reduced, bool cyclic) {
    const std::vector<int> seeds = reduced ? std::vector<int>{1, 2} : std::vector<int>{1, 2, 3};
    json rows = json::array();
    for (const Recipe& r : recipes)
        for (const Variant& v : variants(reduced, r)) {
            // The cyclic part is the loose sample's, tested at the p0 it is made at.
            if (cyclic && r.adhesion_kpa < 1000) continue;
            for (const int seed : seeds) {
                json row = {{"name", label_of(r.name, v.label)},
                            {"sample.generate.seed", seed},
                            {"sample.generate.target_porosity", r.target_porosity},
                            {"sample.generate.adhesion_kPa", r.adhesion_kpa},
                            {"sample.generate.p0_kPa", r.made_at_kpa},
                            {"p0_kPa", cyclic ? r.made_at_kpa : r.test_kpa}};
                for (auto it = v.overrides.begin(); it != v.overrides.end(); ++it)
                    row[it.key()] = it.value();
                // A sample made at the test's p0 is, in the cyclic part, tested there too.
                if (cyclic && v.overrides.contains("sample.generate.p0_kPa"))
                    row["p0_kPa"] = v.overrides["sample.generate.p0_kPa"];
                rows.push_back(row);
            }
        }
    const std::string name =
        std::string("protocol study") + (cyclic ? ", cyclic" : "") + (reduced ? " (reduced)" : "");
    return {
        {"kind", "sweep"}, {"name", name}, {"base", base_spec(reduced, cyclic)}, {"rows", rows}};
}

json summarise_protocol_study(const json& view) {
    const json& columns = view.at("table").at("columns");
    auto column = [&](const std::string& name) -> int {
        for (std::size_t c = 0; c < columns.size(); ++c)
            if (columns[c] == name) return static_cast<int>(c);
        return -1;
    };
    const int name_col = column("name"), state_col = column("state");
    const int p_min_col = column("p_min_kPa"), p0_col = column("p0_kPa");
    const int liquefied_col = column("liquefied");
    // Rows in the order of the spec; groups in the order they first appear.
    std::vector<std::string> order;
    std::map<std::string, std::map<std::string, std::vector<double>>> values;
    std::map<std::string, int> failed, done;
    for (const json& row : view.at("table").at("rows")) {
        const std::string label = name_col >= 0 && row[name_col].is_string()
                                      ? row[name_col].get<std::string>()
                                      : std::string("?");
        if (!done.count(label) && !failed.count(label)) order.push_back(label);
        if (state_col < 0 || row[state_col] != "done") {
            ++failed[label];
            continue;
        }
        ++done[label];
        auto& v = values[label];
        for (const auto& [key, name] : measures) {
            const int c = column(key);
            if (c >= 0 && row[c].is_number()) v[name].push_back(row[c].get<double>());
        }
        // The fraction of draws that liquefied within the cycles run (N_liq counts only those).
        if (liquefied_col >= 0 && row[liquefied_col].is_boolean())
            v["liquefied"].push_back(row[liquefied_col].get<bool>() ? 1.0 : 0.0);
        if (p_min_col >= 0 && p0_col >= 0 && row[p_min_col].is_number() && row[p0_col].is_number())
            v["lowest p'/p0"].push_back(row[p_min_col].get<double>() / row[p0_col].get<double>());
    }
    json groups = json::array();
    for (const std::string& label : order) {
        const std::size_t slash = label.find(" / ");
        json g = {{"recipe", label.substr(0, slash)},
                  {"variant", slash == std::string::npos ? "" : label.substr(slash + 3)},
                  {"draws", done.count(label) ? done.at(label) : 0},
                  {"failed", failed.count(label) ? failed.at(label) : 0},
                  {"mean", json::object()},
                  {"spread", json::object()}};
        for (const auto& [name, xs] : values[label]) {
            double mean = 0, var = 0;
            for (double x : xs) mean += x;
            mean /= static_cast<double>(xs.size());
            for (double x : xs) var += (x - mean) * (x - mean);
            g["mean"][name] = mean;
            g["spread"][name] =
                xs.size() > 1 ? std::sqrt(var / static_cast<double>(xs.size() - 1)) : 0.0;
        }
        groups.push_back(g);
    }
    json names = json::array();
    for (const auto& m : measures) names.push_back(m.second);
    names.push_back("liquefied");
    names.push_back("lowest p'/p0");
    return {{"measures", names}, {"groups", groups}};
}

} // namespace vsl::jobs
