#pragma once
// Deterministic parallel loops: work is cut into fixed-size blocks whose boundaries do not
// depend on the thread count; each block reduces sequentially, and block results are combined
// in block order. Sums are therefore bit-identical for 1 or N threads, whichever thread runs
// which block.
#include <algorithm>
#include <cstddef>
#include <vector>

#include <omp.h>

namespace vsl {

constexpr std::size_t block_size = 1024;
/// Particle blocks are smaller, so that the threads' shares of 10 000 particles move by 2.5 %.
constexpr std::size_t particle_block_size = 256;

inline std::size_t block_count(std::size_t n, std::size_t size = block_size) {
    return (n + size - 1) / size;
}

/// What a loop learns of its threads' speeds, for the next call's shares. The two vCPUs of a
/// shared host can differ by 40 % in speed for minutes, and a thread whose run borders another
/// thread's reads that thread's lines, which costs far more when their CPUs are far apart; a
/// share by cost alone leaves one thread waiting for the other. Scheduling only: which thread
/// runs a block never changes a result.
struct RunBalance {
    std::vector<double> speed; ///< cost per second of each thread's run, smoothed; 0: none yet
    std::vector<std::size_t> start;
};

/// Calls body(block, begin, end) for every block of `size` items, in parallel; body writes to
/// block-indexed slots. Each thread takes a contiguous run of blocks, so that the blocks a
/// thread works on in one loop are near those it works on in the next (pairs and particles
/// are both in space order) and their data stay in its cache. With `cost` (one estimate per
/// block) the runs carry equal cost, without it equal numbers of blocks; with `balance` they
/// carry cost in proportion to the speed each thread showed in the calls before.
template <class Body>
void for_blocks(std::size_t n, int threads, Body&& body, const std::vector<double>* cost = nullptr,
                RunBalance* balance = nullptr, std::size_t size = block_size) {
    const std::size_t nb = block_count(n, size);
    auto run = [&](std::size_t from, std::size_t to) {
        for (std::size_t b = from; b < to; ++b) {
            const std::size_t begin = b * size;
            body(b, begin, std::min(n, begin + size));
        }
    };
    if (threads <= 1 || nb <= 1) {
        run(0, nb);
        return;
    }
    const auto nt = static_cast<std::size_t>(threads);
    const bool costed = cost && cost->size() == nb;
    auto cost_of = [&](std::size_t b) { return costed ? (*cost)[b] : 1.0; };
    if (balance && balance->speed.size() != nt) balance->speed.assign(nt, 0.0);
    const bool timed =
        balance && *std::min_element(balance->speed.begin(), balance->speed.end()) > 0;
    // Run boundaries: block b starts run t when the cost before it reaches the share of the
    // runs before t.
    std::vector<double> share(nt + 1, 0.0);
    for (std::size_t t = 0; t < nt; ++t)
        share[t + 1] = share[t] + (timed ? balance->speed[t] : 1.0);
    double total = 0;
    for (std::size_t b = 0; b < nb; ++b) total += cost_of(b);
    std::vector<std::size_t> start(nt + 1, nb);
    start[0] = 0;
    double before = 0;
    std::size_t t = 1;
    for (std::size_t b = 0; b < nb && t < nt; ++b) {
        while (t < nt && before >= total * share[t] / share[nt]) start[t++] = b;
        before += cost_of(b);
    }
    if (balance) {
        // A boundary moves only by more than one block: a thread's data stays in its cache
        // rather than going back and forth with the timing noise.
        if (balance->start.size() == start.size())
            for (std::size_t k = 1; k < nt; ++k)
                if (start[k] + 1 >= balance->start[k] && start[k] <= balance->start[k] + 1)
                    start[k] = balance->start[k];
        // (The block count may have changed since: a rebuild.)
        for (std::size_t k = 1; k < nt; ++k) start[k] = std::clamp(start[k], start[k - 1], nb);
        balance->start = start;
    }
    std::vector<double> seconds(nt, 0.0);
    // A team may have fewer threads than asked (a nested region gets one): runs go round.
#pragma omp parallel num_threads(threads)
    {
        const auto team = static_cast<std::size_t>(omp_get_num_threads());
        for (auto r = static_cast<std::size_t>(omp_get_thread_num()); r < nt; r += team) {
            const double t0 = omp_get_wtime();
            run(start[r], std::max(start[r], start[r + 1]));
            seconds[r] = omp_get_wtime() - t0;
        }
    }
    if (!balance) return;
    for (std::size_t r = 0; r < nt; ++r) {
        double work = 0;
        for (std::size_t b = start[r]; b < start[r + 1]; ++b) work += cost_of(b);
        // Smoothed over some twenty calls; a run too short to time keeps its estimate.
        if (work <= 0 || seconds[r] <= 1e-6) continue;
        double& v = balance->speed[r];
        v = v > 0 ? v + 0.05 * (work / seconds[r] - v) : work / seconds[r];
    }
}

} // namespace vsl
