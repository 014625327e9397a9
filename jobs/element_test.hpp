#pragma once
// An element test (sections 4.3, 5, 6) on a sample: acquiring it (stored, generated or
// imported), consolidating it to p0, then the loading path chunk by chunk, with what every path
// shares: the main series' rows, the constraint-accuracy extremes and the final summary.
#include "jobs/job_context.hpp"
#include "jobs/paths/loading_path.hpp"
#include "jobs/state_point.hpp"

#include <algorithm>
#include <memory>
#include <optional>

namespace vsl::jobs {

class ElementTest {
  public:
    /// The loading path is chosen here, once for the job.
    explicit ElementTest(JobContext& c);

    /// test_acquire: the sample from the store, the job's own generation or a packing.
    void acquire();
    /// After the sample is in the scene: the test's contact law and numerics, and p0.
    void after_sample_acquired();
    /// test_consolidate: one chunk of the isotropic consolidation to p0.
    void consolidate();
    /// test_setup: the reference state of the strains and the path's controls.
    void setup();
    /// test_main / test_second: one chunk of the loading path.
    void chunk();

    // What the loading paths use.
    JobContext& job() { return c_; }
    const TestSpec& spec() const { return c_.test(); }
    Scene& scene() { return c_.scene(); }
    ProtocolVars& vars() { return c_.vars(); }
    int phase() const { return c_.st.phase; }
    void set_phase(int p) { c_.st.phase = p; }
    nlohmann::json& summary() { return c_.st.summary; }
    StatePoint state_point();
    /// Records a row of the main series (and tracks the extremes).
    void record_row();
    /// True, once per step of total / records, as progress_measure advances.
    bool record_due(double progress_measure, double total);
    /// Records the last row and the summary; the test is done.
    void finish();

  private:
    void track_extremes(const StatePoint& sp);
    /// The snapshot of the row just recorded when one is due: the first row, then evenly in
    /// the path's progress, and the last row (finish) always.
    void snapshot_if_due();
    void take_snapshot();

    JobContext& c_;
    std::unique_ptr<LoadingPath> path_;
    bool finishing_ = false; ///< finish() is recording the last row
};

/// err = max(err, value): the worst value of a constraint error so far.
inline void worst(std::optional<double>& err, double value) {
    err = std::max(err.value_or(0.0), value);
}

} // namespace vsl::jobs
