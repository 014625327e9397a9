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

inline std::size_t block_count(std::size_t n) {
    return (n + block_size - 1) / block_size;
}

/// Calls body(block, begin, end) for every block, in parallel; body writes to block-indexed slots.
/// Each thread takes a contiguous run of blocks, so that the blocks a thread works on in one
/// loop are near those it works on in the next (pairs and particles are both in space order)
/// and their data stay in its cache. With `cost` (one estimate per block) the runs carry
/// equal cost; without, equal numbers of blocks.
template <class Body>
void for_blocks(std::size_t n, int threads, Body&& body,
                const std::vector<double>* cost = nullptr) {
    const std::size_t nb = block_count(n);
    auto run = [&](std::size_t from, std::size_t to) {
        for (std::size_t b = from; b < to; ++b) {
            const std::size_t begin = b * block_size;
            body(b, begin, std::min(n, begin + block_size));
        }
    };
    if (threads <= 1 || nb <= 1) {
        run(0, nb);
        return;
    }
    // Run boundaries: block k starts run t when the cost before it reaches t / threads of all.
    std::vector<std::size_t> start(static_cast<std::size_t>(threads) + 1, nb);
    start[0] = 0;
    if (cost && cost->size() == nb) {
        double total = 0;
        for (double c : *cost) total += c;
        double before = 0;
        std::size_t t = 1;
        for (std::size_t b = 0; b < nb && t < start.size() - 1; ++b) {
            while (t < start.size() - 1 && before >= total * static_cast<double>(t) / threads)
                start[t++] = b;
            before += (*cost)[b];
        }
    } else {
        for (std::size_t t = 1; t < start.size() - 1; ++t)
            start[t] = nb * t / static_cast<std::size_t>(threads);
    }
    // A team may have fewer threads than asked (a nested region gets one): runs go round.
#pragma omp parallel num_threads(threads)
    {
        const auto team = static_cast<std::size_t>(omp_get_num_threads());
        for (auto t = static_cast<std::size_t>(omp_get_thread_num()); t + 1 < start.size();
             t += team)
            run(start[t], std::max(start[t], start[t + 1]));
    }
}

} // namespace vsl
