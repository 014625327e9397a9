#pragma once
// Job specs: typed, validated descriptions of every job kind. Stresses are kPa in JSON and Pa
// here; everything else is SI. validate_spec() returns every problem at once, before queuing.
#include "engine/contact_params.hpp"
#include "engine/psd.hpp"
#include "jobs/paths/program_spec.hpp"
#include "jobs/spec_reader.hpp"

#include <nlohmann/json.hpp>

#include <array>
#include <cstdint>
#include <optional>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

namespace vsl::jobs {

inline constexpr long long max_spheres = 200000;
/// The lowest confining pressure a spec takes (kPa): below a laboratory's lowest (some 5 kPa)
/// by far, and above the pressures (1e-320) at which a job only fails later.
inline constexpr double min_p0_kPa = 0.1;
/// A job's name is a label for lists: longer ones are refused, not stored and paged out.
inline constexpr std::size_t max_name_bytes = 200;
/// The smallest positive rate a spec may give (1/s, kPa/s, deg/s; 0 there means "derived"):
/// slower loadings would need more steps than max_steps allows anyway.
inline constexpr double min_rate = 1e-6;

/// The most snapshots of its sample a test may store over its loading (TestSpec::snapshots),
/// besides the one at its start and the one at its end; each is at most about 280 bytes a sphere
/// (jobs/snapshot.hpp), and a test stores 256 MB of them at most.
inline constexpr int max_snapshots = 50;
/// A test's snapshots when its spec gives none: a few states along the loading for the 3D view.
/// A campaign's tests store their end state only (service/queue/execution.cpp): a campaign of
/// hundreds of tests would store hundreds of MB.
inline constexpr int default_snapshots = 5;

/// Loading-rate and integrator settings shared by every job kind.
struct Numerics {
    /// Target inertial number of the loading (sets strain rates); 3e-3: the cheapest rung of the
    /// accuracy study whose errors stay below the seed scatter in all three tests
    /// (docs/accuracy.md).
    double inertial_number = 3e-3;
    double strain_rate = 0; ///< if > 0, 1/s, used instead of inertial_number
    double damping = 0.2;
    double dt_safety = 0.95;
    double density_scale = 1.0;
    double rotational_inertia_scale = 0; ///< 0: derived at a test's start (set_test_integrator)
    double skin_factor = 0.3;
    int threads = 1;
    int records = 400;              ///< rows of the main series over the test
    double checkpoint_every_s = 30; ///< wall-clock seconds between job checkpoints
    /// Keep the energy budget (work, stored, dissipated) and stop a job whose balance breaks.
    bool track_energy = true;
    /// Steps of the whole job (all its stages) after which it fails with that reason, so that
    /// every job ends: about a day of a 1000-sphere test.
    long long max_steps = 1'000'000'000;
};

/// Section 4.1's stability criteria for "equilibrium".
struct Equilibrium {
    double unbalanced = 0.01;       ///< unbalanced force ratio below this
    double stress_tolerance = 0.01; ///< |p - p0| / p0 below this (stress-controlled axes too)
    long long max_steps = 5000000;
};

/// The preparation choices that section 4.1 leaves open, each with its reading (issue 20,
/// docs/protocol.md). The defaults are the readings the generation has used from the start.
struct PreparationProtocol {
    /// The grading curve sampled as mass passing (the paper's Hostun curve) or as number
    /// passing (YADE's makeCloud without distributeMass).
    GradingReading grading = GradingReading::mass;
    /// Rolling resistance (Eqs. 7-8) during the mu = 0 steps 1-2; the paper names only mu = 0.
    bool rolling_in_steps_1_2 = true;
    /// Step 3 at this constant mu (section 2: "mu is chosen constant in the phases of
    /// generation"); unset: Eq. 4 with the nominal contact law.
    std::optional<double> step3_constant_mu;
    /// Step 2's adhesion ramp lasts the time that straining the sample by this much takes at
    /// the reference rate.
    double adhesion_ramp_strain = 0.02;
    /// An adhesive contact loses its bond at its first slip (YADE's CohFrictMat with fragile =
    /// True) instead of keeping it until Eq. 11 opens it (ContactParams::adhesion_lost_at_slip).
    bool adhesion_lost_at_first_slip = false;
    bool is_default() const {
        return grading == GradingReading::mass && rolling_in_steps_1_2 && !step3_constant_mu &&
               adhesion_ramp_strain == 0.02 && !adhesion_lost_at_first_slip;
    }
};

struct GenerationSpec {
    long long spheres = 1000;
    std::uint64_t seed = 1;
    std::vector<GradingPoint> psd; ///< empty: Hostun RF
    double target_porosity = 0.37; ///< n_t of step 1
    double adhesion = 0;           ///< sigma_A of steps 1-2, Pa
    double p0 = 300e3;             ///< Pa
    double cloud_porosity = 0.7;   ///< starting cloud
    ContactParams contact;         ///< nominal (step 3 on); steps 1-2 use mu = 0 and sigma_A
    Numerics numerics;
    Equilibrium equilibrium;
    PreparationProtocol protocol;
};

/// Where a test's sample comes from: a stored sample, a generation run first, an imported
/// packing, or the sample that another job (a generation job of a campaign) produces.
enum class SampleSource { id, generate, packing, job };

struct SampleRef {
    SampleSource source = SampleSource::generate;
    std::int64_t id = 0; ///< sample id, or job id for SampleSource::job
    GenerationSpec generate;
    std::string packing; ///< packing text (imported, then consolidated to p0)
};

/// Every job kind: the generation, then the element tests in TestKind's order.
enum class JobKind {
    generate,
    drained,
    undrained,
    q_constant,
    cyclic_undrained,
    proportional,
    circular,
    program
};
inline constexpr std::array<std::string_view, 8> job_kind_names{
    "generate",         "drained",      "undrained", "q_constant",
    "cyclic_undrained", "proportional", "circular",  "program"};

/// An element test's kind: a job kind other than `generate` (TestSpec::kind never holds it).
using TestKind = JobKind;

struct TestSpec {
    TestKind kind = TestKind::drained;
    SampleRef sample;
    std::optional<double> p0;             ///< Pa; default: the sample's p0
    std::optional<ContactParams> contact; ///< default: the sample's nominal contact law
    Numerics numerics;
    Equilibrium equilibrium;
    /// Snapshots of the sample stored along the loading, evenly in its progress, with the one
    /// at its start (before loading); 0: its end state only, which every test stores. Unset:
    /// default_snapshots, none for a campaign's tests.
    std::optional<int> snapshots;
    // drained / undrained / q_constant preliminary compression
    double axial_strain_max = 0.2;
    // q_constant (Eq. 18)
    double q_target = 0;                     ///< Pa
    double stress_rate = 0;                  ///< c < 0, Pa/s; 0: derived from the loading rate
    double collapse_strain_rate_factor = 20; ///< collapse when eps1 rate exceeds this x reference
    double collapse_strain = 0.01; ///< ... or when eps1 grew this much past the dilation peak
    // cyclic_undrained
    double q_cyc = 0;       ///< Pa; 0 when given as cyclic_stress_ratio
    double q_cyc_ratio = 0; ///< q_cyc / (2 p0), resolved against the test's p0 when it starts
    long long max_cycles = 100;
    double liquefaction_p_ratio = 0.05;
    double liquefaction_double_amplitude = 0; ///< if > 0, also stop at this DA axial strain
    double instability_strain = 0.005;        ///< |eps1| marking the onset of instability
    /// The softening onset: a half cycle's axial strain excursion above this many times the
    /// first cycle's double amplitude (its secant stiffness below 1/ratio of the first cycle's).
    double softening_ratio = 2;
    double q_rate = 0; ///< Pa/s; 0: derived from the loading rate
    // proportional (Eqs. 13-15)
    double b = 0;
    std::vector<double> strain_turning_points; ///< eps1 targets in sequence
    // circular (Eqs. 16-17)
    double i2_sigma = 0; ///< Pa
    double lode_start_deg = -120, lode_end_deg = 600;
    double lode_rate = 0; ///< deg/s; 0: derived from the loading rate
    // program (jobs/paths/program_spec.hpp)
    ProgramSpec program;
};

struct JobSpec {
    JobKind kind = JobKind::generate; ///< meaningful when parse_spec found no problem
    std::optional<GenerationSpec> generation;
    std::optional<TestSpec> test;
    std::optional<std::string> name;
};

/// Parses and validates; problems is filled with every issue (empty: valid). With `schema`, the
/// fields it reads are written there too (SpecReader::describe_into; jobs/spec_schema.hpp).
JobSpec parse_spec(const nlohmann::json& j, std::vector<Problem>& problems,
                   nlohmann::json* schema = nullptr);
inline std::vector<Problem> validate_spec(const nlohmann::json& j) {
    std::vector<Problem> p;
    parse_spec(j, p);
    return p;
}

/// Why a stored spec (a queued job's row, a job folder's spec.json, a suite's scene) gives no
/// job: its text is not JSON, or it no longer validates. what() is the JSON error, or every
/// problem as "field: message; field: message".
class StoredSpecError : public std::runtime_error {
  public:
    StoredSpecError(const std::string& what, std::vector<Problem> problems)
        : std::runtime_error(what), problems_(std::move(problems)) {}
    /// Empty when the text is not JSON.
    const std::vector<Problem>& problems() const noexcept { return problems_; }
    bool not_json() const noexcept { return problems_.empty(); }

  private:
    std::vector<Problem> problems_;
};

/// The one parser of stored job-spec text: it was validated before it was stored, but the code
/// may have changed since, so every problem is thrown (StoredSpecError), none ignored.
JobSpec parse_stored_spec(std::string_view text);
/// Its two steps, for stored specs of other shapes (a campaign's, jobs/campaign.hpp): the JSON,
/// or StoredSpecError; then StoredSpecError naming every problem, unless there is none.
nlohmann::json parse_stored_json(std::string_view text);
void throw_stored_problems(std::vector<Problem> problems);

/// The spec with every default filled in (what is stored and what runs).
nlohmann::json canonical_spec(const JobSpec& s);

std::vector<std::string> job_kinds();
std::string to_string(JobKind k);

} // namespace vsl::jobs
