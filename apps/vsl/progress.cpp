#include "apps/vsl/progress.hpp"

#include "analysis/text_plot.hpp"

#include <cmath>
#include <cstdio>
#include <unistd.h>

namespace vsl::cli {

ProgressPrinter::ProgressPrinter(std::string label) : label_(std::move(label)), tty_(::isatty(2)) {}

void ProgressPrinter::update(double fraction, double eta_s, const std::string& stage) {
    if (tty_ && fraction < 1 && !draws_.due()) return;
    const std::string line = label_ + " " + analysis::progress_line(fraction, eta_s, stage);
    if (tty_) {
        std::fprintf(stderr, "\r%s\x1b[K", line.c_str());
        dirty_ = true;
    } else if (fraction >= next_) { // a log file: one line per tenth
        std::fprintf(stderr, "%s\n", line.c_str());
        next_ = std::floor(fraction * 10 + 1) / 10;
    }
    std::fflush(stderr);
}

void ProgressPrinter::done() {
    if (dirty_) std::fprintf(stderr, "\n");
    dirty_ = false;
}

} // namespace vsl::cli
