#pragma once
// A loading path of the element tests: how it sets the cell's controls up, what each chunk does
// (progress, rows, the path's turns and its end) and which constraint errors it tracks. Chosen
// once per job; a path holds no state of its own (all of it is in the checkpointed
// ProtocolVars), so that a resumed job continues bit-identically.
#include "jobs/spec.hpp"
#include "jobs/state_point.hpp"

#include <memory>

namespace vsl::jobs {

class ElementTest;

/// A stress-controlled ramp's derived rate: the amplitude in the time the sample strains this
/// much at the reference rate (a cyclic quarter cycle, a program's ramp or cycles).
inline constexpr double ramp_reference_strain = 0.002;

class LoadingPath {
  public:
    virtual ~LoadingPath() = default;
    /// The controls at the start of the loading (after the common set-up; before the first row).
    virtual void setup(ElementTest& t, double rate, double p0) = 0;
    /// After each chunk, at the state sp reached.
    virtual void chunk(ElementTest& t, const StatePoint& sp) = 0;
    /// The path's constraint errors at a recorded row (rows after the first).
    virtual void extremes(ElementTest& t, const StatePoint& sp) = 0;
    /// The cycle count of the rows' "cycle" column (the cyclic path's half cycles by default).
    virtual double cycles(ElementTest& t) const;
};

std::unique_ptr<LoadingPath> make_loading_path(TestKind kind);

// One per file under jobs/paths/.
std::unique_ptr<LoadingPath> make_drained_path();
std::unique_ptr<LoadingPath> make_undrained_path();
std::unique_ptr<LoadingPath> make_q_constant_path();
std::unique_ptr<LoadingPath> make_cyclic_path();
std::unique_ptr<LoadingPath> make_proportional_path();
std::unique_ptr<LoadingPath> make_circular_path();
std::unique_ptr<LoadingPath> make_program_path();

/// Monotonic axial compression: eps1 at the rate, sigma2 = sigma3 = p0 held (Figs. 7-8); the
/// first stage of the q-constant path too.
void start_drained_compression(ElementTest& t, double rate, double p0);
/// The lateral stress error of a drained compression, relative to p0.
void track_lateral_stress(ElementTest& t, const StatePoint& sp);

} // namespace vsl::jobs
