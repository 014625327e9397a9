#include "engine/cloud.hpp"

#include "engine/spatial_order.hpp"

#include <algorithm>
#include <cmath>
#include <functional>
#include <stdexcept>

namespace vsl {

Packing random_cloud(std::size_t n, const SizeDistribution& psd, double porosity, Rng& rng) {
    if (n == 0) throw std::invalid_argument("spheres must be >= 1");
    if (!(porosity >= 0.6 && porosity < 1))
        throw std::invalid_argument("cloud porosity must be in [0.6, 1)");
    std::vector<double> radii = psd.sample_radii(n, rng);
    std::sort(radii.begin(), radii.end(), std::greater<>());
    double vs = 0;
    for (double r : radii) vs += 4.0 / 3.0 * pi * r * r * r;
    const double side = std::cbrt(vs / (1 - porosity));

    Packing p;
    p.h = Mat3::Identity() * side;
    const double r_max = radii.front();
    const int nb = std::max(1, static_cast<int>(side / (2 * r_max)));
    const double bin = side / nb;
    std::vector<std::vector<Index>> bins(static_cast<std::size_t>(nb) * nb * nb);
    auto bin_index = [&](int a, int b, int c) {
        auto w = [&](int q) { return ((q % nb) + nb) % nb; };
        return (static_cast<std::size_t>(w(a)) * nb + w(b)) * nb + w(c);
    };
    p.positions.reserve(n);
    p.radii.reserve(n);
    const int reach = nb >= 3 ? 1 : 0;
    for (double r : radii) {
        bool placed = false;
        for (int attempt = 0; attempt < 100000 && !placed; ++attempt) {
            const Vec3 x(rng.uniform(0, side), rng.uniform(0, side), rng.uniform(0, side));
            const int a = std::min(nb - 1, int(x[0] / bin)), b = std::min(nb - 1, int(x[1] / bin)),
                      c = std::min(nb - 1, int(x[2] / bin));
            bool free = true;
            for (int da = -reach; da <= reach && free; ++da)
                for (int db = -reach; db <= reach && free; ++db)
                    for (int dc = -reach; dc <= reach && free; ++dc) {
                        const auto& list =
                            nb >= 3 ? bins[bin_index(a + da, b + db, c + dc)] : bins[0];
                        for (Index q : list) {
                            Vec3 d = p.positions[q] - x;
                            for (int k = 0; k < 3; ++k) d[k] -= side * std::round(d[k] / side);
                            const double rr = r + p.radii[q];
                            if (d.squaredNorm() < rr * rr) {
                                free = false;
                                break;
                            }
                        }
                    }
            if (free) {
                bins[nb >= 3 ? bin_index(a, b, c) : 0].push_back(
                    static_cast<Index>(p.radii.size()));
                p.positions.push_back(x);
                p.radii.push_back(r);
                placed = true;
            }
        }
        if (!placed)
            throw std::invalid_argument("cloud: could not place all spheres; raise the porosity");
    }
    sort_spatially(p);
    return p;
}

} // namespace vsl
