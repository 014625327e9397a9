#pragma once
// A job's or campaign's progress on stderr: one redrawn line on a terminal, one line per tenth
// in a log file.
#include "jobs/pacer.hpp"

#include <chrono>
#include <string>

namespace vsl::cli {

class ProgressPrinter {
  public:
    explicit ProgressPrinter(std::string label);
    void update(double fraction, double eta_s, const std::string& stage);
    /// Ends the redrawn line, if one was drawn.
    void done();

  private:
    std::string label_;
    bool tty_;
    bool dirty_ = false;
    double next_ = 0;
    jobs::Pacer draws_{std::chrono::milliseconds(100)};
};

} // namespace vsl::cli
