#pragma once
// At most once per interval of wall time: how progress, series and checkpoints of a running job
// are paced, in the runner and in whoever receives them.
#include <chrono>

namespace vsl::jobs {

class Pacer {
  public:
    using Clock = std::chrono::steady_clock;
    /// `ready_now`: the first due() is true at once; otherwise one interval from now.
    template <class Rep, class Period>
    explicit Pacer(std::chrono::duration<Rep, Period> every, bool ready_now = true)
        : every_(std::chrono::duration_cast<Clock::duration>(every)),
          last_(Clock::now() - (ready_now ? every_ : Clock::duration::zero())) {}

    /// True, and the interval starts again, when one has passed since the last true.
    bool due() {
        const auto now = Clock::now();
        if (now - last_ < every_) return false;
        last_ = now;
        return true;
    }

  private:
    Clock::duration every_;
    Clock::time_point last_;
};

} // namespace vsl::jobs
