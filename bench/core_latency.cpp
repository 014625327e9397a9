// Round trip of a cache line between two CPUs (each thread pinned to one), as a gauge of where
// the host put this machine's vCPUs: tens of ns within a core complex, hundreds across dies or
// sockets. Threads that share data (vsl's OpenMP loops) pay that at every cache line they hand
// over; processes that do not (LAMMPS' MPI ranks) hardly do. Printed by thread_scaling.sh.
//
//   core_latency [CPU_A=0] [CPU_B=1]
#include <pthread.h>
#include <sched.h>

#include <atomic>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <thread>

namespace {

bool pin(int cpu) {
    cpu_set_t set;
    CPU_ZERO(&set);
    CPU_SET(cpu, &set);
    return pthread_setaffinity_np(pthread_self(), sizeof set, &set) == 0;
}

} // namespace

int main(int argc, char** argv) {
    const int a = argc > 1 ? std::atoi(argv[1]) : 0, b = argc > 2 ? std::atoi(argv[2]) : 1;
    constexpr int trips = 200000;
    alignas(64) std::atomic<int> flag{0};
    bool pinned_b = false;
    std::thread other([&] {
        pinned_b = pin(b);
        for (int k = 0; k < trips; ++k) {
            while (flag.load(std::memory_order_acquire) != 1) {
            }
            flag.store(0, std::memory_order_release);
        }
    });
    const bool pinned_a = pin(a);
    const auto t0 = std::chrono::steady_clock::now();
    for (int k = 0; k < trips; ++k) {
        flag.store(1, std::memory_order_release);
        while (flag.load(std::memory_order_acquire) != 0) {
        }
    }
    const auto t1 = std::chrono::steady_clock::now();
    other.join();
    if (!pinned_a || !pinned_b) {
        std::fprintf(stderr, "core_latency: cannot pin to CPUs %d and %d\n", a, b);
        return 1;
    }
    std::printf("core_latency cpus=%d,%d round_trip_ns=%.0f\n", a, b,
                std::chrono::duration<double, std::nano>(t1 - t0).count() / trips);
    return 0;
}
