#include "jobs/spec_schema.hpp"

#include "jobs/campaign.hpp"
#include "jobs/spec.hpp"

namespace vsl::jobs {

namespace {

using nlohmann::json;

// Optional blocks that a reader visits only when they are given, so each example gives them.
const json contact_with_constant_mu = {{"constant_mu", 0.5}};
const json generation_example = {{"contact", contact_with_constant_mu}};
const char* packing_example = "1 0 0 0 1 0 0 0 1\n0.5 0.5 0.5 0.1\n";

/// The sample sources a test can name, each taking its own branch of read_sample.
std::vector<json> sample_examples() {
    return {{{"id", 1}},
            {{"job", 1}},
            {{"packing", packing_example}, {"consolidation", generation_example}},
            {{"generate", generation_example}}};
}

/// Programs whose stages take each branch of the reads: every control for every component
/// (each component's schema is its own), both waveforms, every stop condition, each preset.
std::vector<json> program_examples() {
    json stop = json::object();
    for (std::size_t q = 0; q < stop_quantities; ++q)
        for (std::size_t t = 0; t < stop_test_names.size(); ++t)
            stop[stop_key(StopQuantity(q), StopTest(t))] = 0.5;
    stop["steps"] = 1000;
    stop["cycles"] = 1;
    const json cycles = {{"low_kPa", -10}, {"high_kPa", 10}, {"stress_rate_kPa_s", 0}};
    json sine = cycles;
    sine["waveform"] = "sine";
    const std::vector<json> controls = {{{"rate", 1}},
                                        {{"target_kPa", 100}, {"gain", 0.05}},
                                        {{"ramp_kPa", 100}, {"stress_rate_kPa_s", 0}},
                                        {{"hold", true}},
                                        {{"cycles", cycles}},
                                        {{"cycles", sine}},
                                        {{"free", true}}};
    json stages = json::array();
    for (const json& c : controls) {
        json control = json::object();
        for (const auto name : component_names) control[std::string(name)] = c;
        stages.push_back({{"name", "a"},
                          {"drainage", "constant_volume"},
                          {"jaky_phi_deg", 30},
                          {"control", control},
                          {"stop", stop}});
    }
    return {{{"stages", stages}},
            {{"preset", {{"name", "k0"}, {"s11_kPa", 200}, {"rate", 1}, {"phi_deg", 30}}}},
            {{"preset", {{"name", "simple_shear"}, {"gamma12", 0.1}, {"rate", 1}}}},
            {{"preset",
              {{"name", "cyclic_simple_shear"},
               {"csr", 0.1},
               {"waveform", "triangle"},
               {"max_cycles", 10},
               {"ru", 0.95},
               {"gamma_single_amplitude", 0.0375}}}}};
}

/// The kind-specific fields that exclude one another (cyclic: q_cyc_kPa or the ratio).
std::vector<json> kind_examples(const std::string& kind) {
    if (kind == "q_constant") return {{{"q_kPa", 100}}};
    if (kind == "circular") return {{{"I2_kPa", 100}}};
    if (kind == "program") return program_examples();
    if (kind == "cyclic_undrained") return {{{"q_cyc_kPa", 30}}, {{"cyclic_stress_ratio", 0.1}}};
    return {json::object()};
}

/// Pins "kind" to one value, so that the kinds' schemas exclude one another in a oneOf; the
/// fields the reads require (q_kPa of a q-constant path, I2_kPa of a circular one) stay required.
void pin_kind(json& schema, const std::string& kind) {
    schema["properties"]["kind"] = {{"type", "string"}, {"enum", {kind}}};
    json required = json::array({"kind"});
    for (const json& name : schema.value("required", json::array()))
        if (name != "kind") required.push_back(name);
    schema["required"] = std::move(required);
}

} // namespace

json job_spec_schemas() {
    json all = json::object();
    for (const std::string& kind : job_kinds()) {
        json schema = json::object();
        std::vector<json> examples;
        if (kind == "generate") {
            examples.push_back({{"kind", kind}, {"contact", contact_with_constant_mu}});
        } else {
            for (const json& sample : sample_examples())
                for (json spec : kind_examples(kind)) {
                    spec.update({{"kind", kind},
                                 {"sample", sample},
                                 {"p0_kPa", 300},
                                 {"contact", contact_with_constant_mu}});
                    examples.push_back(spec);
                }
        }
        for (const json& spec : examples) {
            std::vector<Problem> ignored; // the examples only steer the reads
            parse_spec(spec, ignored, &schema);
        }
        pin_kind(schema, kind);
        all[kind] = std::move(schema);
    }
    return all;
}

json campaign_spec_schemas() {
    const json generated_sample = {{"generate", json::object()}};
    const std::vector<std::pair<std::string, json>> examples = {
        {"liquefaction_curve",
         {{"sample", generated_sample},
          {"amplitudes", {0.1}},
          {"seeds", {1}},
          {"test", json::object()}}},
        {"sweep",
         {{"base", {{"kind", "drained"}, {"sample", generated_sample}}},
          {"rows", {{{"axial_strain_max", 0.1}}}}}},
        {"accuracy_study",
         {{"tests",
           {{{"label", "d"}, {"spec", {{"kind", "drained"}, {"sample", generated_sample}}}}}},
          {"ladders", {{"numerics.inertial_number", {0.01, 0.005}}}},
          {"seeds", {2}}}},
        // the adaptive kinds (jobs/adaptive_campaign.hpp), as docs/calibration.md gives them
        {"sample_target",
         {{"generate",
           {{"spheres", 1000}, {"p0_kPa", 350}, {"target_porosity", 0.4}, {"adhesion_kPa", 300}}},
          {"target", {{"n0", 0.369}, {"n0_tolerance", 0.003}}},
          {"draws", 3},
          {"max_rounds", 6}}},
        {"calibration",
         {{"states",
           {{"dense", {{"spheres", 1000}, {"target_porosity", 0.37}, {"adhesion_kPa", 300}}},
            {"loose", {{"spheres", 1000}, {"target_porosity", 0.46}, {"adhesion_kPa", 3000}}}}},
          {"references",
           {{{"id", 1}, {"state", "dense"}, {"p0_kPa", 200}},
            {{"id", 2}, {"state", "loose"}, {"p0_kPa", 300}}}},
          {"test", {{"axial_strain_max", 0.2}}},
          {"parameters",
           {{"mu_min", {{"min", 0.05}, {"max", 1}, {"start", 0.2}}}, {"eta_r", {{"start", 0.5}}}}},
          {"budget", 40},
          {"batch", 4},
          {"draws", 1}}},
    };
    json all = json::object();
    for (const auto& [kind, body] : examples) {
        json schema = json::object();
        json spec = body;
        spec["kind"] = kind;
        std::vector<Problem> ignored;
        plan_campaign(spec, ignored, &schema);
        pin_kind(schema, kind);
        all[kind] = std::move(schema);
    }
    return all;
}

} // namespace vsl::jobs
