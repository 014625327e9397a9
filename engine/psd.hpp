#pragma once
// Particle size distributions given as a grading curve: (diameter, cumulative mass fraction
// passing) points, interpolated linearly in log(diameter) as grading curves are drawn.
#include "engine/rng.hpp"

#include <string>
#include <vector>

namespace vsl {

struct GradingPoint {
    double diameter;     ///< m
    double mass_passing; ///< cumulative mass fraction in [0, 1]
};

/// How the curve's fraction is read when radii are drawn. The paper (section 4.1) gives the
/// grading of Hostun sand, a mass passing; YADE's makeCloud reads its psdCumm as a number
/// passing unless distributeMass is set, so a sample made from the same curve there has more
/// large spheres. Both readings are kept so that a protocol study can compare them.
enum class GradingReading { mass, number };

class SizeDistribution {
  public:
    /// Throws std::invalid_argument naming the problem if the curve is not a valid grading curve
    /// (at least two points, diameters strictly increasing and positive, fractions non-decreasing
    /// from 0 to 1).
    explicit SizeDistribution(std::vector<GradingPoint> curve,
                              GradingReading reading = GradingReading::mass);

    /// Hostun sand RF as used in the reference paper (section 4.3, Fig. 4): diameters 0.125 to
    /// 0.63 mm, D50 = 0.35 mm, Cu = D60/D10 = 1.8.
    static SizeDistribution hostun_rf(GradingReading reading = GradingReading::mass);

    /// Diameter at a given mass fraction passing (D50 = diameter_at(0.5)).
    double diameter_at(double mass_passing) const;
    double d_min() const { return curve_.front().diameter; }
    double d_max() const { return curve_.back().diameter; }
    double uniformity_coefficient() const { return diameter_at(0.6) / diameter_at(0.1); }

    /// Draws n radii whose mass distribution (GradingReading::mass: the number density is the
    /// mass density divided by d^3, tabulated finely in log(d)) or number distribution
    /// (GradingReading::number) follows the curve.
    std::vector<double> sample_radii(std::size_t n, Rng& rng) const;

    const std::vector<GradingPoint>& curve() const { return curve_; }

  private:
    std::vector<GradingPoint> curve_;
    std::vector<double> log_d_;      // fine table of log(d)
    std::vector<double> number_cdf_; // cumulative number fraction on that table
};

} // namespace vsl
