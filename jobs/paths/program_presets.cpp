// The presets of a loading program (docs/programs.md): laboratory tests written as stages, so
// that a K0 compression or a cyclic simple shear is one field, and its stages are what is
// stored (the canonical spec writes them out).
#include "jobs/paths/program_spec.hpp"

#include <cmath>

namespace vsl::jobs {

namespace {

constexpr double kPa = 1e3;

ComponentControl rate(double r) {
    ComponentControl c;
    c.rate = r;
    return c;
}

/// A stage with the three normal strains held (rate 0) and no shear: what each preset changes.
Stage held_stage(const std::string& name) {
    Stage s;
    s.name = name;
    for (int k = 0; k < 6; ++k) s.control[k] = rate(0);
    return s;
}

/// K0 compression: the vertical strain (x1) at the reference rate, no lateral strain, until
/// the vertical stress reaches s11_kPa; the summary sets K0 beside Jaky's 1 - sin phi' when
/// phi_deg is given.
Stage k0(SpecReader& r) {
    Stage s = held_stage("K0 compression");
    s.control[0] = rate(r.number("rate", 1, 1e-3, 1e3));
    s.stop.push_back(
        {StopQuantity::s11, StopTest::above, r.required_number("s11_kPa", 0, 1e6, true) * kPa});
    if (r.has("phi_deg")) s.jaky_phi_deg = r.number("phi_deg", 30, 0, 90, true, true);
    return s;
}

/// Drained simple shear in the 1-2 plane (x1 vertical): s11 held at its value after the
/// consolidation, the horizontal strains held, gamma12 at the reference rate to gamma12.
Stage simple_shear(SpecReader& r) {
    Stage s = held_stage("simple shear");
    s.control[0].mode = ControlMode::hold;
    s.control[5] = rate(r.number("rate", 1, 1e-3, 1e3));
    s.stop.push_back(
        {StopQuantity::gamma12, StopTest::above, r.required_number("gamma12", 0, 1, true)});
    return s;
}

/// Constant-volume cyclic simple shear at CSR = tau_cyc / sigma_v0' (sigma_v0' = p0 after the
/// isotropic consolidation), to liquefaction by r_u on s11 or by the single-amplitude shear
/// strain, or to max_cycles.
Stage cyclic_simple_shear(SpecReader& r, std::optional<double> p0) {
    Stage s = held_stage("cyclic simple shear");
    s.drainage = Drainage::constant_volume;
    const double csr = r.required_number("csr", 0, 2, true);
    if (!p0)
        r.problem("csr", "needs the test's p0_kPa (tau_cyc = csr x sigma_v0', sigma_v0' = p0)");
    ComponentControl& c = s.control[5];
    c.mode = ControlMode::cycles;
    c.high = csr * p0.value_or(0);
    c.low = -c.high;
    c.waveform = r.choice("waveform", "triangle", {"triangle", "sine"}) == "sine"
                     ? Waveform::sine
                     : Waveform::triangle;
    s.max_cycles = r.integer("max_cycles", 100, 1, 1000000);
    s.stop.push_back({StopQuantity::ru_11, StopTest::above, r.number("ru", 0.95, 0, 1, true)});
    s.stop.push_back({StopQuantity::gamma12, StopTest::abs_above,
                      r.number("gamma_single_amplitude", 0.0375, 0, 1, true)});
    return s;
}

} // namespace

std::vector<Stage> read_preset(SpecReader r, std::optional<double> p0) {
    if (!r.has("name"))
        r.problem("name", "is required: one of k0, simple_shear, cyclic_simple_shear");
    const std::string name = r.choice("name", "", {"k0", "simple_shear", "cyclic_simple_shear"});
    std::vector<Stage> stages;
    if (name == "k0")
        stages.push_back(k0(r));
    else if (name == "simple_shear")
        stages.push_back(simple_shear(r));
    else if (name == "cyclic_simple_shear")
        stages.push_back(cyclic_simple_shear(r, p0));
    r.finish();
    return stages;
}

} // namespace vsl::jobs
