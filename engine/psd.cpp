#include "engine/psd.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace vsl {

namespace {
constexpr int table_size = 2048;
}

SizeDistribution::SizeDistribution(std::vector<GradingPoint> curve, GradingReading reading)
    : curve_(std::move(curve)) {
    if (curve_.size() < 2)
        throw std::invalid_argument("psd: at least two (diameter, mass_passing) points required");
    for (std::size_t k = 0; k < curve_.size(); ++k) {
        const auto& p = curve_[k];
        if (!(p.diameter > 0))
            throw std::invalid_argument("psd[" + std::to_string(k) + "].diameter must be > 0");
        if (!(p.mass_passing >= 0 && p.mass_passing <= 1))
            throw std::invalid_argument("psd[" + std::to_string(k) +
                                        "].mass_passing must be in [0, 1]");
        if (k > 0 && !(p.diameter > curve_[k - 1].diameter))
            throw std::invalid_argument("psd[" + std::to_string(k) +
                                        "].diameter must be larger than the previous one");
        if (k > 0 && p.mass_passing < curve_[k - 1].mass_passing)
            throw std::invalid_argument("psd[" + std::to_string(k) +
                                        "].mass_passing must not decrease");
    }
    if (curve_.front().mass_passing != 0 || curve_.back().mass_passing != 1)
        throw std::invalid_argument("psd: mass_passing must go from 0 (first point) to 1 (last)");

    // Tabulate the number CDF: dN ∝ dM / d^3 (mass reading), or the curve itself (number).
    const double l0 = std::log(d_min()), l1 = std::log(d_max());
    log_d_.resize(table_size + 1);
    number_cdf_.assign(table_size + 1, 0.0);
    for (int k = 0; k <= table_size; ++k) log_d_[k] = l0 + (l1 - l0) * k / table_size;
    auto passing_at = [&](double ld) {
        const double d = std::exp(ld);
        auto it = std::upper_bound(curve_.begin(), curve_.end(), d,
                                   [](double v, const GradingPoint& p) { return v < p.diameter; });
        if (it == curve_.begin()) return 0.0;
        if (it == curve_.end()) return 1.0;
        const auto& a = *(it - 1);
        const auto& b = *it;
        const double t =
            (ld - std::log(a.diameter)) / (std::log(b.diameter) - std::log(a.diameter));
        return a.mass_passing + t * (b.mass_passing - a.mass_passing);
    };
    if (reading == GradingReading::number) {
        for (int k = 0; k <= table_size; ++k) number_cdf_[k] = passing_at(log_d_[k]);
        return;
    }
    for (int k = 1; k <= table_size; ++k) {
        const double dm = passing_at(log_d_[k]) - passing_at(log_d_[k - 1]);
        const double dmid = std::exp(0.5 * (log_d_[k] + log_d_[k - 1]));
        number_cdf_[k] = number_cdf_[k - 1] + dm / (dmid * dmid * dmid);
    }
    const double total = number_cdf_.back();
    if (!(total > 0)) throw std::invalid_argument("psd: the curve holds no mass");
    for (auto& v : number_cdf_) v /= total;
}

SizeDistribution SizeDistribution::hostun_rf(GradingReading reading) {
    // Read off Fig. 4 and adjusted so that D50 = 0.35 mm and D60/D10 = 0.387/0.215 = 1.8.
    return SizeDistribution({{0.125e-3, 0.00},
                             {0.215e-3, 0.10},
                             {0.300e-3, 0.33},
                             {0.350e-3, 0.50},
                             {0.387e-3, 0.60},
                             {0.450e-3, 0.80},
                             {0.530e-3, 0.93},
                             {0.630e-3, 1.00}},
                            reading);
}

double SizeDistribution::diameter_at(double f) const {
    f = std::clamp(f, 0.0, 1.0);
    for (std::size_t k = 1; k < curve_.size(); ++k) {
        const auto& a = curve_[k - 1];
        const auto& b = curve_[k];
        if (f <= b.mass_passing && b.mass_passing > a.mass_passing) {
            const double t = (f - a.mass_passing) / (b.mass_passing - a.mass_passing);
            return std::exp(std::log(a.diameter) +
                            t * (std::log(b.diameter) - std::log(a.diameter)));
        }
    }
    return d_max();
}

std::vector<double> SizeDistribution::sample_radii(std::size_t n, Rng& rng) const {
    std::vector<double> radii(n);
    for (auto& r : radii) {
        const double u = rng.uniform();
        const auto it = std::upper_bound(number_cdf_.begin(), number_cdf_.end(), u);
        const std::size_t k = std::clamp<std::size_t>(it - number_cdf_.begin(), 1, table_size);
        const double c0 = number_cdf_[k - 1], c1 = number_cdf_[k];
        const double t = c1 > c0 ? (u - c0) / (c1 - c0) : 0.5;
        r = 0.5 * std::exp(log_d_[k - 1] + t * (log_d_[k] - log_d_[k - 1]));
    }
    return radii;
}

} // namespace vsl
