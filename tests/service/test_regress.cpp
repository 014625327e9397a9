// `vsl regress`: the comparison pieces on made-up outputs, then the command on a copy of two of
// the project's scenes (regress/suite): unchanged it passes; a contact parameter changed by 5 %
// drifts; a missing baseline is a suite error; --update records the change, which then passes.
#include "regress/regress.hpp"
#include "service_fixtures.hpp"

#include <cstdlib>
#include <fstream>
#include <sstream>
#include <sys/wait.h>

using namespace vsl::regress;
using nlohmann::json;
using vsl::service::test::Run;
using vsl::service::test::slurp;
using vsl::service::test::TempDir;
namespace fs = std::filesystem;
namespace jobs = vsl::jobs;

namespace {

/// A path in single quotes, for a shell command line (appended: GCC 12 warns, -Wrestrict, on
/// "'" + std::string).
std::string quoted(const std::string& path) {
    std::string q = "'";
    q += path;
    q += "'";
    return q;
}

/// `vsl regress ARGS` with both streams captured.
Run regress(const TempDir& dir, const std::string& args) {
    return vsl::service::test::run_vsl(dir, "regress " + args);
}

bool has(const std::string& text, const std::string& part) {
    return text.find(part) != std::string::npos;
}

/// Two of the project's scenes with their packing and committed baselines, in `dir`/suite.
fs::path copy_suite(const TempDir& dir, const std::vector<std::string>& scenes) {
    const fs::path from = fs::path(VSL_SOURCE_DIR) / "regress" / "suite";
    const fs::path to = dir.path() / "suite";
    fs::create_directories(to / "baselines");
    fs::copy(from / "samples", to / "samples", fs::copy_options::recursive);
    if (fs::exists(from / "tolerances.json")) fs::copy(from / "tolerances.json", to);
    for (const auto& s : scenes) {
        fs::copy(from / (s + ".json"), to);
        fs::copy(from / "baselines" / (s + ".json"), to / "baselines");
    }
    return to;
}

/// Multiplies one contact parameter of the scene's test by `factor` (the sample is unchanged).
void scale_contact(const fs::path& scene, const std::string& param, double def, double factor) {
    json spec = json::parse(slurp(scene));
    json& law = spec["contact"];
    if (!law.is_object()) law = json::object();
    law[param] = law.value(param, def) * factor;
    std::ofstream(scene) << spec.dump(1);
}

jobs::JobOutput made_up_output() {
    jobs::JobOutput o;
    o.summary = {{"q_peak_kPa", 100.0},
                 {"liquefied", false},
                 {"N_liq", nullptr},
                 {"peak", {{"eps1", 0.01}}},
                 {"steps", 1234}};
    jobs::Series s("main", {"eps1", "q_kPa"});
    for (int i = 0; i <= 10; ++i) s.add({0.001 * i, 10.0 * i});
    o.series.push_back(s);
    return o;
}

} // namespace

TEST_CASE("regress: globs, tolerances and flattened summaries", "[service][regress]") {
    CHECK(glob_match("*", "dilation_peak.q_kPa"));
    CHECK(glob_match("*_kPa", "dilation_peak.q_kPa"));
    CHECK(glob_match("max_*", "max_p_error"));
    CHECK_FALSE(glob_match("max_*", "q_max"));
    CHECK(glob_match("*eps*", "state.eps_v"));
    CHECK_FALSE(glob_match("dt", "dt2"));
    CHECK(Tolerance{0.5, 0.01, 0}.allowed(300, 0) == Approx(3.0));
    CHECK(Tolerance{0.5, 0.01, 0}.allowed(10, 0) == Approx(0.5));
    CHECK(Tolerance{0, 0, 0.02}.allowed(1, 200) == Approx(4.0));
    const auto flat = flatten(made_up_output().summary);
    CHECK(flat.at("peak.eps1") == 0.01);
    CHECK(flat.at("N_liq").is_null());
    CHECK(flat.count("peak") == 0);
}

TEST_CASE("regress: a baseline made from an output passes it, and changes fail by kind",
          "[service][regress]") {
    Rules rules;
    rules.summary = {{"steps", true, {}, ""}, {"*", false, {0, 0.01, 0}, ""}};
    rules.curves["drained"] = {{"main", "eps1", {"q_kPa"}, 5, {0, 0, 0.02}}};
    const jobs::JobOutput base = made_up_output();
    const Baseline b = make_baseline("drained", base, rules, nullptr);
    CHECK(b.summary.count("steps") == 0); // ignored by the rules
    REQUIRE(b.curves.size() == 1);
    CHECK(b.curves[0].at == std::vector<double>{0, 0.0025, 0.005, 0.0075, 0.01});
    CHECK(b.curves[0].values[2] == Approx(50));
    for (const auto& c : compare(b, base, rules)) CHECK(c.pass);

    jobs::JobOutput now = base;
    now.summary["q_peak_kPa"] = 100.5; // within 1 %
    now.summary["liquefied"] = true;
    now.summary["extra"] = 1.0;
    now.summary.erase("N_liq");
    now.series[0].data[1][5] = 54; // q at eps1 = 0.005: 4 over a range of 100 allows 2
    std::map<std::string, Check> by;
    for (const auto& c : compare(b, now, rules)) by[c.quantity] = c;
    CHECK(by.at("q_peak_kPa").pass);
    CHECK_FALSE(by.at("liquefied").pass);
    CHECK(by.at("N_liq").note == "no longer in the summary");
    CHECK(by.at("extra").note == "not in the baseline");
    CHECK_FALSE(by.at("main:q_kPa(eps1=0.005)").pass);
    CHECK(*by.at("main:q_kPa(eps1=0.005)").diff == Approx(4));
    CHECK(by.at("main:q_kPa(eps1=0.0025)").pass);

    // An update keeps a tolerance chosen in the previous baseline.
    Baseline chosen = b;
    chosen.summary["q_peak_kPa"].tolerance = {7, 0, 0};
    const Baseline again = make_baseline("drained", now, rules, &chosen);
    CHECK(again.summary.at("q_peak_kPa").tolerance.abs == 7);
    CHECK(again.summary.at("q_peak_kPa").value == 100.5);
}

TEST_CASE("vsl regress: passes unchanged, drifts on a 5 % contact change, --update records it",
          "[service][regress]") {
    TempDir dir;
    const fs::path suite = copy_suite(dir, {"drained", "undrained"});
    const std::string arg = quoted(suite.string());

    Run r = regress(dir, arg);
    INFO(r.out << r.err);
    CHECK(r.code == 0);
    CHECK(has(r.out, "all within tolerance"));
    CHECK_FALSE(has(r.out, "beyond tolerance:"));

    // Ec of both tests +5 % (alpha_r +5 % of the loose undrained test moved only its p_end
    // beyond tolerance once its step followed the contact network).
    scale_contact(suite / "drained.json", "Ec_MPa", 500, 1.05);
    scale_contact(suite / "undrained.json", "Ec_MPa", 500, 1.05);
    r = regress(dir, arg + " --report '" + dir.file("report.json") + "'");
    INFO(r.out << r.err);
    CHECK(r.code == 1);
    CHECK(has(r.out, "beyond tolerance:"));
    CHECK(has(r.out, "scene"));
    CHECK(has(r.out, "2 drifted"));
    const json report = json::parse(slurp(dir.file("report.json")));
    // Drift in the response itself, not only in dt (which follows Ec and alpha_r exactly).
    for (const auto& s : report["scenes"]) {
        INFO(s["scene"]);
        CHECK_FALSE(s["pass"].get<bool>());
        int physical = 0;
        for (const auto& c : s["checks"])
            physical += !c["pass"].get<bool>() && c["quantity"] != "dt" ? 1 : 0;
        CHECK(physical >= 3);
    }

    // Only the drained scene: the other one is neither run nor reported.
    r = regress(dir, arg + " --only drained");
    CHECK(r.code == 1);
    CHECK_FALSE(has(r.out, "undrained"));

    fs::remove(suite / "baselines" / "undrained.json");
    r = regress(dir, arg);
    INFO(r.out << r.err);
    CHECK(r.code == 2);
    CHECK(has(r.err, "undrained"));
    CHECK(has(r.err, "--update"));

    r = regress(dir, arg + " --update");
    INFO(r.out << r.err);
    CHECK(r.code == 0);
    CHECK(fs::exists(suite / "baselines" / "undrained.json"));
    r = regress(dir, arg + " --threads 2");
    INFO(r.out << r.err);
    CHECK(r.code == 0);
    CHECK(has(r.out, "all within tolerance"));
}

TEST_CASE("vsl regress: bad suites are errors naming the file and the field",
          "[service][regress]") {
    TempDir dir;
    const fs::path suite = copy_suite(dir, {"drained"});
    const std::string arg = quoted(suite.string());

    json b = json::parse(slurp(suite / "baselines" / "drained.json"));
    b["summary"]["q_peak_kPa"]["rel"] = -1;
    std::ofstream(suite / "baselines" / "drained.json") << b.dump();
    Run r = regress(dir, arg);
    CHECK(r.code == 2);
    CHECK(has(r.err, "baselines/drained.json"));
    CHECK(has(r.err, "summary.q_peak_kPa.rel"));

    std::ofstream(suite / "tolerances.json") << R"({"summary": [{"match": "*", "abs": "x"}]})";
    r = regress(dir, arg);
    CHECK(r.code == 2);
    CHECK(has(r.err, "tolerances.json"));
    CHECK(has(r.err, "summary[0].abs"));
    fs::remove(suite / "tolerances.json");

    std::ofstream(suite / "bad.json") << R"({"kind": "drained", "sample": {"id": 3}})";
    r = regress(dir, arg);
    CHECK(r.code == 2);
    CHECK(has(r.err, "bad.json"));
    CHECK(has(r.err, "sample.id"));

    CHECK(regress(dir, "").code == 2);
    CHECK(regress(dir, quoted(dir.file("nowhere"))).code == 2);
    CHECK(regress(dir, arg + " --only nosuch").code == 2);
}
