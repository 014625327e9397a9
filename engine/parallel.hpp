#pragma once
// Deterministic parallel loops: work is cut into fixed-size blocks whose boundaries do not
// depend on the thread count; each block reduces sequentially, and block results are combined
// in block order. Sums are therefore bit-identical for 1 or N threads.
#include <algorithm>
#include <cstddef>
#include <vector>

namespace vsl {

constexpr std::size_t block_size = 1024;

inline std::size_t block_count(std::size_t n) {
    return (n + block_size - 1) / block_size;
}

/// Calls body(block, begin, end) for every block, in parallel; body writes to block-indexed slots.
template <class Body>
void for_blocks(std::size_t n, int threads, Body&& body) {
    const long nb = static_cast<long>(block_count(n));
#pragma omp parallel for schedule(dynamic, 1) num_threads(threads) if (threads > 1 && nb > 1)
    for (long b = 0; b < nb; ++b) {
        const std::size_t begin = static_cast<std::size_t>(b) * block_size;
        body(static_cast<std::size_t>(b), begin, std::min(n, begin + block_size));
    }
}

} // namespace vsl
