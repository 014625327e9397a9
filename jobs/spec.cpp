#include "jobs/spec.hpp"

#include "common/enum_names.hpp"
#include "jobs/json_text.hpp"

#include "engine/packing_io.hpp"

#include <algorithm>
#include <cmath>

namespace vsl::jobs {

namespace {

constexpr double kPa = 1e3;
constexpr double inf = 1e300;

ContactParams read_contact(SpecReader r) {
    ContactParams c;
    c.young_c = r.number("Ec_MPa", c.young_c / 1e6, 0, 1e7, true) * 1e6;
    c.alpha_t = r.number("alpha_t", c.alpha_t, 0, 10, true);
    c.alpha_r = r.number("alpha_r", c.alpha_r, 0, 1000);
    c.mu_min = r.number("mu_min", c.mu_min, 0, 100);
    c.mu_max = r.number("mu_max", c.mu_max, 0, 100);
    c.sigma_c_ref = r.number("sigma_c_ref_kPa", c.sigma_c_ref / kPa, 0, 1e9, true) * kPa;
    c.eta_r = r.number("eta_r", c.eta_r, 0, 100);
    if (r.has("constant_mu")) {
        c.use_constant_mu = true;
        c.constant_mu = r.number("constant_mu", 0.5, 0, 100);
    }
    if (c.mu_min > c.mu_max) r.problem("mu_min", "must be <= mu_max");
    r.finish();
    return c;
}

/// A number that is 0 ("derived", the default) or in [lo, hi], one side of zero.
double read_derived_or(SpecReader& r, const std::string& key, double lo, double hi,
                       const std::string& description) {
    r.describe(key, {{"type", "number"},
                     {"default", 0},
                     {"anyOf", {{{"enum", {0}}}, {{"minimum", lo}, {"maximum", hi}}}},
                     {"description", "0: " + description}});
    const double x = r.number(key, 0, std::min(lo, 0.0), std::max(hi, 0.0));
    if (x != 0 && (x < lo || x > hi)) {
        r.problem(key, "must be 0 (derived) or in " + range_text(lo, hi, false, false));
        return 0;
    }
    return x;
}

/// A rate where 0 means "derived from the loading rate": 0 or a magnitude in [min_rate, hi].
double read_rate(SpecReader& r, const std::string& key, double hi, double sign = 1) {
    return sign > 0 ? read_derived_or(r, key, min_rate, hi, "derived from the loading rate")
                    : read_derived_or(r, key, -hi, -min_rate, "derived from the loading rate");
}

Numerics read_numerics(SpecReader r) {
    Numerics n;
    n.inertial_number = r.number("inertial_number", n.inertial_number, min_rate, 1);
    n.strain_rate = read_rate(r, "strain_rate", 1e6);
    n.damping = r.number("damping", n.damping, 0, 1, false, true);
    n.dt_safety = r.number("dt_safety", n.dt_safety, 0, 1, true);
    n.density_scale = r.number("density_scale", n.density_scale, 1, 1e12);
    n.rotational_inertia_scale = read_derived_or(
        r, "rotational_inertia_scale", 1, 1e6,
        "derived at a drained test's start so that spins are no stiffer than translations (1 in "
        "generation and in undrained, q-constant and cyclic tests); else the factor on the "
        "moments of inertia");
    n.skin_factor = r.number("skin_factor", n.skin_factor, 0, 2, true);
    n.threads = static_cast<int>(r.integer("threads", n.threads, 1, 256));
    n.records = static_cast<int>(r.integer("records", n.records, 10, 1000000));
    n.checkpoint_every_s = r.number("checkpoint_every_s", n.checkpoint_every_s, 0.01, 1e6);
    n.track_energy = r.boolean("track_energy", n.track_energy);
    n.max_steps = r.integer("max_steps", n.max_steps, 1, 100'000'000'000LL);
    r.finish();
    return n;
}

Equilibrium read_equilibrium(SpecReader r) {
    Equilibrium e;
    e.unbalanced = r.number("unbalanced", e.unbalanced, 0, 1, true);
    e.stress_tolerance = r.number("stress_tolerance", e.stress_tolerance, 0, 1, true);
    e.max_steps = r.integer("max_steps", e.max_steps, 1, 10000000000LL);
    r.finish();
    return e;
}

std::vector<GradingPoint> read_psd(SpecReader& r, const std::string& key) {
    std::vector<GradingPoint> psd;
    const auto& v = r.raw(
        key,
        {{"type", "array"},
         {"description", "[diameter_mm, mass_passing] pairs"},
         {"items",
          {{"type", "array"}, {"items", {{"type", "number"}}}, {"minItems", 2}, {"maxItems", 2}}}});
    if (v.is_null()) return psd;
    if (!v.is_array()) {
        r.problem(key, "must be a list of [diameter_mm, mass_passing] pairs");
        return psd;
    }
    for (std::size_t k = 0; k < v.size(); ++k) {
        if (!v[k].is_array() || v[k].size() != 2 || !v[k][0].is_number() || !v[k][1].is_number()) {
            r.problem(key + "[" + std::to_string(k) + "]", "must be [diameter_mm, mass_passing]");
            return {};
        }
        psd.push_back({v[k][0].get<double>() * 1e-3, v[k][1].get<double>()});
    }
    try {
        SizeDistribution check(psd);
    } catch (const std::exception& e) {
        r.problem(key, e.what());
        return {};
    }
    return psd;
}

PreparationProtocol read_protocol(SpecReader r) {
    PreparationProtocol p;
    p.grading = r.choice("grading", "mass", {"mass", "number"}) == "number" ? GradingReading::number
                                                                            : GradingReading::mass;
    p.rolling_in_steps_1_2 = r.boolean("rolling_in_steps_1_2", p.rolling_in_steps_1_2);
    r.describe("step3_constant_mu",
               {{"type", "number"},
                {"minimum", 0},
                {"maximum", 10},
                {"description", "absent: Eq. 4 with the nominal contact law"}});
    if (r.has("step3_constant_mu")) p.step3_constant_mu = r.number("step3_constant_mu", 0.5, 0, 10);
    p.adhesion_ramp_strain =
        r.number("adhesion_ramp_strain", p.adhesion_ramp_strain, 1e-4, 1, false, false);
    p.adhesion_lost_at_first_slip =
        r.boolean("adhesion_lost_at_first_slip", p.adhesion_lost_at_first_slip);
    r.finish();
    return p;
}

GenerationSpec read_generation(SpecReader r) {
    GenerationSpec g;
    // Fewer and the periodic cell is so small that a large sphere meets its own image.
    g.spheres = r.integer("spheres", g.spheres, 50, max_spheres);
    g.seed = static_cast<std::uint64_t>(r.integer("seed", 1, 0, (1LL << 62)));
    g.psd = read_psd(r, "psd");
    g.target_porosity = r.number("target_porosity", g.target_porosity, 0, 1, true, true);
    g.adhesion = r.number("adhesion_kPa", 0, 0, 1e9) * kPa;
    g.p0 = r.number("p0_kPa", g.p0 / kPa, min_p0_kPa, 1e6) * kPa;
    g.cloud_porosity = r.number("cloud_porosity", g.cloud_porosity, 0.6, 1, false, true);
    g.contact = read_contact(r.object("contact"));
    g.numerics = read_numerics(r.object("numerics"));
    g.equilibrium = read_equilibrium(r.object("equilibrium"));
    g.protocol = read_protocol(r.object("protocol"));
    if (g.target_porosity >= g.cloud_porosity)
        r.problem("target_porosity",
                  "must be below cloud_porosity (" + std::to_string(g.cloud_porosity) + ")");
    r.finish();
    return g;
}

/// An imported packing is parsed and checked here, before the job is queued, rather than by the
/// worker that runs it: a bad one then gets a 400 naming it, not a failed job later.
void check_packing(SpecReader& r, const std::string& text) {
    Packing p;
    try {
        p = parse_packing(text);
    } catch (const std::invalid_argument& e) {
        r.problem("packing", e.what());
        return;
    }
    if (static_cast<long long>(p.radii.size()) > max_spheres) {
        r.problem("packing", "has " + std::to_string(p.radii.size()) + " spheres; at most " +
                                 std::to_string(max_spheres) + " are accepted");
        return;
    }
    // The cell's three widths (det H over the area of the opposite face): a sphere as wide as
    // half of one meets its own image.
    const Mat3 inv = p.h.inverse();
    double width = INFINITY;
    for (int k = 0; k < 3; ++k)
        width = std::min(width, p.h.determinant() /
                                    p.h.col((k + 1) % 3).cross(p.h.col((k + 2) % 3)).norm());
    for (std::size_t i = 0; i < p.radii.size(); ++i) {
        const Vec3 f = inv * p.positions[i];
        // Saved samples are wrapped only at neighbour rebuilds, so a centre may lie up to a
        // skin outside: 0.1 of the cell allows that and refuses what no cell holds.
        if (!(f.minCoeff() >= -0.1 && f.maxCoeff() <= 1.1)) {
            r.problem("packing", "sphere " + std::to_string(i + 1) +
                                     " lies outside the cell (fractional coordinates must be in "
                                     "[-0.1, 1.1])");
            return;
        }
        if (!(p.radii[i] < 0.5 * width)) {
            r.problem("packing", "sphere " + std::to_string(i + 1) +
                                     " has a radius of at least half the cell's width");
            return;
        }
    }
}

SampleRef read_sample(SpecReader r) {
    SampleRef s;
    const int given =
        int(r.has("id")) + int(r.has("generate")) + int(r.has("packing")) + int(r.has("job"));
    if (given != 1) {
        r.problem("", "give exactly one of: id, generate, packing, job");
    }
    if (r.has("id")) {
        s.source = SampleSource::id;
        s.id = r.integer("id", 0, 1, (1LL << 62));
    } else if (r.has("job")) {
        s.source = SampleSource::job;
        s.id = r.integer("job", 0, 1, (1LL << 62));
    } else if (r.has("packing")) {
        s.source = SampleSource::packing;
        s.packing = r.optional_string("packing").value_or("");
        check_packing(r, s.packing);
        s.generate = read_generation(r.object("consolidation"));
    } else {
        s.source = SampleSource::generate;
        s.generate = read_generation(r.object("generate"));
    }
    r.finish();
    return s;
}

TestSpec read_test(SpecReader& r, TestKind kind) {
    TestSpec t;
    t.kind = kind;
    if (!r.has("sample"))
        r.problem("sample",
                  "is required: {\"id\": N}, {\"generate\": {...}} or {\"packing\": \"...\"}");
    t.sample = read_sample(r.object("sample"));
    if (r.has("p0_kPa")) t.p0 = r.number("p0_kPa", 300, min_p0_kPa, 1e6) * kPa;
    if (r.has("contact")) t.contact = read_contact(r.object("contact"));
    t.numerics = read_numerics(r.object("numerics"));
    t.equilibrium = read_equilibrium(r.object("equilibrium"));
    r.describe(
        "snapshots",
        {{"description",
          "states of the sample stored along the loading for the 3D view and the VTK "
          "series, with the one before loading; 0: the end state only, which every test "
          "stores. At most about 280 bytes a sphere each, 256 MB a test at most (a large "
          "sample gets fewer); unset: " +
              std::to_string(default_snapshots) + ", 0 (the end only) for a campaign's tests"}});
    const bool snapshots_given = r.has("snapshots");
    const auto snapshots = r.integer("snapshots", default_snapshots, 0, max_snapshots);
    if (snapshots_given) t.snapshots = static_cast<int>(snapshots);
    switch (kind) {
    case TestKind::generate: // a generation is no test (parse_spec reads it apart)
        break;
    case TestKind::drained:
    case TestKind::undrained:
        t.axial_strain_max = r.number("axial_strain_max", t.axial_strain_max, 0, 1, true);
        break;
    case TestKind::q_constant:
        t.axial_strain_max = r.number("axial_strain_max", t.axial_strain_max, 0, 1, true);
        t.q_target = r.required_number("q_kPa", 0, 1e6, true) * kPa;
        t.stress_rate = read_rate(r, "stress_rate_kPa_s", 1e12, -1) * kPa;
        t.collapse_strain_rate_factor =
            r.number("collapse_strain_rate_factor", t.collapse_strain_rate_factor, 1, 1e6, true);
        t.collapse_strain = r.number("collapse_strain", t.collapse_strain, 0, 1, true);
        break;
    case TestKind::cyclic_undrained:
        if (r.has("q_cyc_kPa") == r.has("cyclic_stress_ratio"))
            r.problem("q_cyc_kPa", "give exactly one of q_cyc_kPa (kPa) and cyclic_stress_ratio "
                                   "(q_cyc / (2 p0), in (0, 5])");
        // Both read when both are given: the one problem above, not a second "unknown field"
        // on the one left unread.
        if (r.has("cyclic_stress_ratio"))
            t.q_cyc_ratio = r.number("cyclic_stress_ratio", 0, 0, 5, true);
        if (r.has("q_cyc_kPa") || !r.has("cyclic_stress_ratio"))
            t.q_cyc = r.number("q_cyc_kPa", 0, 0, 1e6, true) * kPa;
        t.max_cycles = r.integer("max_cycles", t.max_cycles, 1, 1000000);
        t.liquefaction_p_ratio =
            r.number("liquefaction_p_ratio", t.liquefaction_p_ratio, 0, 1, true, true);
        t.liquefaction_double_amplitude =
            r.number("liquefaction_double_amplitude", 0, 0, 1, false, false);
        t.instability_strain = r.number("instability_strain", t.instability_strain, 0, 1, true);
        t.softening_ratio = r.number("softening_ratio", t.softening_ratio, 1, 1000, true);
        t.q_rate = read_rate(r, "q_rate_kPa_s", 1e12) * kPa;
        break;
    case TestKind::proportional: {
        t.b = r.number("b", 0, 0, 1);
        const auto& v = r.raw("strain_turning_points", {{"type", "array"},
                                                        {"minItems", 1},
                                                        {"items",
                                                         {{"type", "number"},
                                                          {"minimum", -1},
                                                          {"maximum", 1},
                                                          {"exclusiveMinimum", true},
                                                          {"exclusiveMaximum", true}}}});
        if (v.is_null()) {
            t.strain_turning_points = {0.06, 0.022, 0.06, 0.022, 0.06};
        } else if (!v.is_array() || v.empty()) {
            r.problem("strain_turning_points",
                      "must be a non-empty list of eps1 values in (-1, 1)");
        } else {
            for (std::size_t k = 0; k < v.size(); ++k) {
                if (!v[k].is_number() || std::abs(v[k].get<double>()) >= 1) {
                    r.problem("strain_turning_points[" + std::to_string(k) + "]",
                              "must be a number in (-1, 1)");
                    continue;
                }
                t.strain_turning_points.push_back(v[k].get<double>());
            }
        }
        break;
    }
    case TestKind::circular:
        t.i2_sigma = r.required_number("I2_kPa", 0, 1e6, true) * kPa;
        t.lode_start_deg = r.number("lode_start_deg", t.lode_start_deg, -3600, 3600);
        t.lode_end_deg = r.number("lode_end_deg", t.lode_end_deg, -3600, 3600);
        t.lode_rate = read_rate(r, "lode_rate_deg_s", 1e12);
        if (t.lode_end_deg <= t.lode_start_deg)
            r.problem("lode_end_deg", "must be larger than lode_start_deg");
        break;
    case TestKind::program:
        t.program = read_program(r, t.p0);
        break;
    }
    return t;
}

} // namespace

std::vector<std::string> job_kinds() {
    return {job_kind_names.begin(), job_kind_names.end()};
}

std::string to_string(JobKind k) {
    return std::string(enum_name(k, job_kind_names));
}

nlohmann::json parse_stored_json(std::string_view text) {
    try {
        return parse_json_text(text);
    } catch (const JsonTextError& e) {
        throw StoredSpecError(e.what(), {});
    }
}

void throw_stored_problems(std::vector<Problem> problems) {
    if (problems.empty()) return;
    std::string all;
    for (const auto& p : problems) all += (all.empty() ? "" : "; ") + p.field + ": " + p.message;
    throw StoredSpecError(all, std::move(problems));
}

JobSpec parse_stored_spec(std::string_view text) {
    std::vector<Problem> problems;
    JobSpec spec = parse_spec(parse_stored_json(text), problems);
    throw_stored_problems(std::move(problems));
    return spec;
}

JobSpec parse_spec(const nlohmann::json& j, std::vector<Problem>& problems,
                   nlohmann::json* schema) {
    JobSpec s;
    SpecReader r(j, "", problems);
    if (schema) r.describe_into(*schema);
    if (!r.has("kind")) {
        std::string known;
        for (const auto& k : job_kinds()) known += (known.empty() ? "" : ", ") + k;
        r.problem("kind", "is required: one of " + known);
        r.raw("kind");
        r.finish();
        return s;
    }
    // An unknown kind is a problem that names the known ones (SpecReader::choice), never
    // another kind.
    const std::string kind = r.choice("kind", "", job_kinds());
    s.name = r.optional_string("name", max_name_bytes);
    // set by the service for campaign members
    r.raw("campaign_id", {{"type", "integer"}, {"minimum", 1}});
    const auto job_kind = enum_from_name<JobKind>(kind, job_kind_names);
    if (!job_kind) return s;
    s.kind = *job_kind;
    if (s.kind == JobKind::generate) {
        // A generation spec is the job itself: its fields sit beside "kind" (which this reader
        // has read, as name and campaign_id, so that its finish() passes them).
        s.generation = read_generation(r);
        return s;
    }
    s.test = read_test(r, s.kind);
    r.finish();
    return s;
}

namespace {

nlohmann::json contact_json(const ContactParams& c) {
    nlohmann::json j = {{"Ec_MPa", c.young_c / 1e6}, {"alpha_t", c.alpha_t},
                        {"alpha_r", c.alpha_r},      {"mu_min", c.mu_min},
                        {"mu_max", c.mu_max},        {"sigma_c_ref_kPa", c.sigma_c_ref / kPa},
                        {"eta_r", c.eta_r}};
    if (c.use_constant_mu) j["constant_mu"] = c.constant_mu;
    return j;
}

nlohmann::json numerics_json(const Numerics& n) {
    return {{"inertial_number", n.inertial_number},
            {"strain_rate", n.strain_rate},
            {"damping", n.damping},
            {"dt_safety", n.dt_safety},
            {"density_scale", n.density_scale},
            {"rotational_inertia_scale", n.rotational_inertia_scale},
            {"skin_factor", n.skin_factor},
            {"threads", n.threads},
            {"records", n.records},
            {"checkpoint_every_s", n.checkpoint_every_s},
            {"track_energy", n.track_energy},
            {"max_steps", n.max_steps}};
}

nlohmann::json equilibrium_json(const Equilibrium& e) {
    return {{"unbalanced", e.unbalanced},
            {"stress_tolerance", e.stress_tolerance},
            {"max_steps", e.max_steps}};
}

nlohmann::json generation_json(const GenerationSpec& g) {
    nlohmann::json j = {{"spheres", g.spheres},
                        {"seed", g.seed},
                        {"target_porosity", g.target_porosity},
                        {"adhesion_kPa", g.adhesion / kPa},
                        {"p0_kPa", g.p0 / kPa},
                        {"cloud_porosity", g.cloud_porosity},
                        {"contact", contact_json(g.contact)},
                        {"numerics", numerics_json(g.numerics)},
                        {"equilibrium", equilibrium_json(g.equilibrium)}};
    // Written only when it differs from the default, so that the canonical specs (and the
    // jobs' idempotency keys) of the specs before it stay as they were.
    if (!g.protocol.is_default()) {
        const PreparationProtocol& p = g.protocol;
        j["protocol"] = {{"grading", p.grading == GradingReading::number ? "number" : "mass"},
                         {"rolling_in_steps_1_2", p.rolling_in_steps_1_2},
                         {"adhesion_ramp_strain", p.adhesion_ramp_strain}};
        if (p.step3_constant_mu) j["protocol"]["step3_constant_mu"] = *p.step3_constant_mu;
        // Written only when set, for the same reason.
        if (p.adhesion_lost_at_first_slip) j["protocol"]["adhesion_lost_at_first_slip"] = true;
    }
    if (!g.psd.empty()) {
        j["psd"] = nlohmann::json::array();
        for (const auto& p : g.psd) j["psd"].push_back({p.diameter * 1e3, p.mass_passing});
    }
    return j;
}

} // namespace

nlohmann::json canonical_spec(const JobSpec& s) {
    nlohmann::json j;
    if (s.generation) {
        j = generation_json(*s.generation);
        j["kind"] = "generate";
    } else if (s.test) {
        const TestSpec& t = *s.test;
        j["kind"] = to_string(t.kind);
        nlohmann::json sample;
        switch (t.sample.source) {
        case SampleSource::id:
            sample = {{"id", t.sample.id}};
            break;
        case SampleSource::job:
            sample = {{"job", t.sample.id}};
            break;
        case SampleSource::generate:
            sample = {{"generate", generation_json(t.sample.generate)}};
            break;
        case SampleSource::packing:
            sample = {{"packing", t.sample.packing},
                      {"consolidation", generation_json(t.sample.generate)}};
            break;
        }
        j["sample"] = sample;
        if (t.p0) j["p0_kPa"] = *t.p0 / kPa;
        if (t.contact) j["contact"] = contact_json(*t.contact);
        j["numerics"] = numerics_json(t.numerics);
        j["equilibrium"] = equilibrium_json(t.equilibrium);
        // Written only when given, so that the canonical specs before it stay as they were.
        if (t.snapshots) j["snapshots"] = *t.snapshots;
        switch (t.kind) {
        case TestKind::generate:
            break;
        case TestKind::drained:
        case TestKind::undrained:
            j["axial_strain_max"] = t.axial_strain_max;
            break;
        case TestKind::q_constant:
            j["axial_strain_max"] = t.axial_strain_max;
            j["q_kPa"] = t.q_target / kPa;
            j["stress_rate_kPa_s"] = t.stress_rate / kPa;
            j["collapse_strain_rate_factor"] = t.collapse_strain_rate_factor;
            j["collapse_strain"] = t.collapse_strain;
            break;
        case TestKind::cyclic_undrained:
            if (t.q_cyc_ratio > 0)
                j["cyclic_stress_ratio"] = t.q_cyc_ratio;
            else
                j["q_cyc_kPa"] = t.q_cyc / kPa;
            j["max_cycles"] = t.max_cycles;
            j["liquefaction_p_ratio"] = t.liquefaction_p_ratio;
            j["liquefaction_double_amplitude"] = t.liquefaction_double_amplitude;
            j["instability_strain"] = t.instability_strain;
            j["softening_ratio"] = t.softening_ratio;
            j["q_rate_kPa_s"] = t.q_rate / kPa;
            break;
        case TestKind::proportional:
            j["b"] = t.b;
            j["strain_turning_points"] = t.strain_turning_points;
            break;
        case TestKind::circular:
            j["I2_kPa"] = t.i2_sigma / kPa;
            j["lode_start_deg"] = t.lode_start_deg;
            j["lode_end_deg"] = t.lode_end_deg;
            j["lode_rate_deg_s"] = t.lode_rate;
            break;
        case TestKind::program:
            j["stages"] = program_json(t.program);
            break;
        }
    }
    if (s.name) j["name"] = *s.name;
    return j;
}

} // namespace vsl::jobs
