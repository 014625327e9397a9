#include "apps/vsl/signals.hpp"

namespace vsl::cli {

std::atomic<bool> worker_stop{false};

extern "C" void on_worker_signal(int) {
    worker_stop = true;
}

} // namespace vsl::cli
