#include "engine/spatial_order.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <utility>

namespace vsl {

namespace {

/// The bits of v (10 of them) two places apart, for interleaving three coordinates.
std::uint64_t spread(std::uint64_t v) {
    std::uint64_t r = 0;
    for (int b = 0; b < 10; ++b) r |= ((v >> b) & 1u) << (3 * b);
    return r;
}

} // namespace

void sort_spatially(Packing& p) {
    const Mat3 h_inv = p.h.inverse();
    const std::size_t n = p.radii.size();
    std::vector<std::pair<std::uint64_t, std::size_t>> key(n);
    for (std::size_t k = 0; k < n; ++k) {
        const Vec3 r = h_inv * p.positions[k];
        std::uint64_t q[3];
        for (int a = 0; a < 3; ++a) {
            const double f = r[a] - std::floor(r[a]);
            q[a] = static_cast<std::uint64_t>(std::min(1023.0, std::floor(f * 1024)));
        }
        // The slab (the top bits of z) first, then the Morton code of x, y and z in the slab.
        const std::uint64_t slab = q[2] >> (10 - slab_bits);
        const std::uint64_t in_slab = q[2] & ((1u << (10 - slab_bits)) - 1);
        key[k] = {slab << 32 | spread(q[0]) | spread(q[1]) << 1 | spread(in_slab) << 2, k};
    }
    std::sort(key.begin(), key.end());
    Packing q;
    q.h = p.h;
    for (const auto& [code, k] : key) {
        q.positions.push_back(p.positions[k]);
        q.radii.push_back(p.radii[k]);
    }
    p = std::move(q);
}

} // namespace vsl
