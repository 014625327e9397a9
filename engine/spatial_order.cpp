#include "engine/spatial_order.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <utility>

namespace vsl {

void sort_spatially(Packing& p) {
    const Mat3 h_inv = p.h.inverse();
    auto spread = [](std::uint64_t v) {
        std::uint64_t r = 0;
        for (int b = 0; b < 10; ++b) r |= ((v >> b) & 1u) << (3 * b);
        return r;
    };
    const std::size_t n = p.radii.size();
    std::vector<std::pair<std::uint64_t, std::size_t>> key(n);
    for (std::size_t k = 0; k < n; ++k) {
        Vec3 r = h_inv * p.positions[k];
        std::uint64_t code = 0;
        for (int a = 0; a < 3; ++a) {
            const double f = r[a] - std::floor(r[a]);
            const auto q = static_cast<std::uint64_t>(std::min(1023.0, std::floor(f * 1024)));
            code |= spread(q) << a;
        }
        key[k] = {code, k};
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
