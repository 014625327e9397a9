#pragma once
// Signals of the long-running commands: the service's Ctrl-C as a flag on its own thread, and
// the stop flag of a worker or Slurm task process.
#include <atomic>
#include <chrono>
#include <condition_variable>
#include <csignal>
#include <mutex>
#include <thread>

namespace vsl::cli {

/// Blocks SIGINT/SIGTERM in every thread made after it and takes them on its own thread, so a
/// Ctrl-C becomes a flag the program checks (and child processes unblock them before exec).
class SignalWaiter {
  public:
    SignalWaiter() {
        sigemptyset(&set_);
        sigaddset(&set_, SIGINT);
        sigaddset(&set_, SIGTERM);
        pthread_sigmask(SIG_BLOCK, &set_, nullptr);
        std::signal(SIGPIPE, SIG_IGN);
        thread_ = std::thread([this] {
            int sig = 0;
            while (sigwait(&set_, &sig) == 0) {
                if (quit_.load()) return;
                std::lock_guard lock(mutex_);
                signalled_ = true;
                cv_.notify_all();
                if (sig == SIGTERM || sig == SIGINT) return;
            }
        });
    }
    ~SignalWaiter() {
        quit_ = true;
        {
            std::lock_guard lock(mutex_);
            if (!signalled_) pthread_kill(thread_.native_handle(), SIGTERM);
        }
        thread_.join();
    }
    bool signalled() {
        std::lock_guard lock(mutex_);
        return signalled_;
    }
    void wait() {
        std::unique_lock lock(mutex_);
        cv_.wait(lock, [this] { return signalled_; });
    }
    /// True when signalled within `d`.
    bool wait_for(std::chrono::milliseconds d) {
        std::unique_lock lock(mutex_);
        return cv_.wait_for(lock, d, [this] { return signalled_; });
    }

  private:
    sigset_t set_{};
    std::atomic<bool> quit_{false};
    std::mutex mutex_;
    std::condition_variable cv_;
    bool signalled_ = false;
    std::thread thread_;
};

/// Set by on_worker_signal: a worker or task finishes its step, checkpoints and exits.
extern std::atomic<bool> worker_stop;
extern "C" void on_worker_signal(int);

} // namespace vsl::cli
