#include "engine/measure.hpp"

#include <algorithm>
#include <cmath>

namespace vsl {

double solid_volume(const Scene& s) {
    double v = 0;
    for (double r : s.particles.radius) v += 4.0 / 3.0 * pi * r * r * r;
    return v;
}

double porosity(const Scene& s) {
    return 1.0 - solid_volume(s) / s.cell.volume();
}

namespace {
/// Touching contacts per sphere.
std::vector<int> contact_counts(const Scene& s) {
    std::vector<int> count(s.particles.size(), 0);
    for (std::size_t k = 0; k < s.contacts.size(); ++k)
        if (s.contacts.touching[k]) {
            ++count[s.contacts.i[k]];
            ++count[s.contacts.j[k]];
        }
    return count;
}
} // namespace

Connectivity connectivity(const Scene& s) {
    const std::vector<int> count = contact_counts(s);
    Connectivity c;
    for (std::size_t k = 0; k < s.contacts.size(); ++k)
        c.contacts += s.contacts.touching[k] ? 1 : 0;
    const double n = static_cast<double>(s.particles.size());
    const double n0 = static_cast<double>(std::count(count.begin(), count.end(), 0));
    const double n1 = static_cast<double>(std::count(count.begin(), count.end(), 1));
    c.z = 2.0 * static_cast<double>(c.contacts) / n;
    const double active = n - n0 - n1;
    c.z_m = active > 0 ? (2.0 * static_cast<double>(c.contacts) - n1) / active : 0.0;
    return c;
}

Microstructure microstructure(const Scene& s) {
    const auto& C = s.contacts;
    const auto& P = s.particles;
    const auto shifts = s.cell.shift_vectors();
    const std::vector<int> count = contact_counts(s);
    std::vector<double> fn;
    Mat3 fabric = Mat3::Zero();
    for (std::size_t k = 0; k < C.size(); ++k) {
        if (!C.touching[k]) continue;
        const Vec3 n = (P.pos[C.j[k]] - P.pos[C.i[k]] + shifts[C.shift[k]]).normalized();
        fabric += n * n.transpose();
        fn.push_back(std::abs(C.force_of(k).dot(n)));
    }
    Microstructure m;
    const double spheres = static_cast<double>(P.size());
    if (spheres == 0) return m;
    m.rattlers = static_cast<double>(std::count(count.begin(), count.end(), 0)) / spheres;
    m.single_contact = static_cast<double>(std::count(count.begin(), count.end(), 1)) / spheres;
    if (fn.empty()) return m;
    const double contacts = static_cast<double>(fn.size());
    double mean = 0;
    for (double f : fn) mean += f;
    mean /= contacts;
    m.strong_contacts = static_cast<double>(std::count_if(fn.begin(), fn.end(),
                                                          [&](double f) { return f > mean; })) /
                        contacts;
    fabric /= contacts;
    const Mat3 dev = fabric - Mat3::Identity() * (fabric.trace() / 3.0);
    m.anisotropy = 7.5 * std::sqrt(1.5 * (dev.array() * dev.array()).sum());
    return m;
}

double unbalanced_force_ratio(const Scene& s) {
    double sum_net = 0, sum_contact = 0;
    std::size_t nc = 0;
    for (const auto& f : s.particles.force) sum_net += f.norm();
    for (std::size_t k = 0; k < s.contacts.size(); ++k)
        if (s.contacts.touching[k]) {
            sum_contact += s.contacts.force_of(k).norm();
            ++nc;
        }
    if (nc == 0 || sum_contact == 0) return 0.0;
    return (sum_net / static_cast<double>(s.particles.size())) /
           (sum_contact / static_cast<double>(nc));
}

DeepestContact deepest_contact(const Scene& s, double limit) {
    const auto& P = s.particles;
    const auto& C = s.contacts;
    const auto shifts = s.cell.shift_vectors();
    DeepestContact d;
    double force_sum = 0, overlap_sum = 0;
    std::size_t touching = 0;
    for (std::size_t k = 0; k < C.size(); ++k) {
        if (!C.touching[k]) continue;
        const double ri = P.radius[C.i[k]], rj = P.radius[C.j[k]];
        const double delta = ri + rj - (P.pos[C.j[k]] - P.pos[C.i[k]] + shifts[C.shift[k]]).norm();
        const double r_mean = 2 * ri * rj / (ri + rj);                 // Eq. 6
        const double fn = s.contact_params().young_c * r_mean * delta; // Eqs. 1, 9
        force_sum += std::abs(fn);
        overlap_sum += delta / r_mean;
        ++touching;
        d.beyond += delta / r_mean > limit ? 1 : 0;
        if (delta / r_mean > d.overlap_ratio) {
            d.overlap_ratio = delta / r_mean;
            d.r_small = std::min(ri, rj);
            d.r_large = std::max(ri, rj);
            d.normal_force = fn;
        }
    }
    d.touching = touching;
    if (touching > 0) {
        d.mean_normal_force = force_sum / static_cast<double>(touching);
        d.mean_overlap_ratio = overlap_sum / static_cast<double>(touching);
    }
    return d;
}

double kinetic_energy(const Scene& s) {
    const auto& P = s.particles;
    double e = 0;
    for (std::size_t k = 0; k < P.size(); ++k)
        e += 0.5 * (P.vel[k].squaredNorm() / P.inv_mass[k] +
                    P.angvel[k].squaredNorm() / P.inv_inertia[k]);
    return e;
}

double elastic_energy(const Scene& s) {
    const auto& P = s.particles;
    const auto& C = s.contacts;
    const auto& cp = s.contact_params();
    const auto shifts = s.cell.shift_vectors();
    const bool rolling = cp.rolling();
    double e = 0;
    for (std::size_t k = 0; k < C.size(); ++k) {
        const Index i = C.i[k], j = C.j[k];
        const double ri = P.radius[i], rj = P.radius[j];
        const double delta = ri + rj - (P.pos[j] - P.pos[i] + shifts[C.shift[k]]).norm();
        // A pair that overlaps before any force pass has seen it (an imported packing) already
        // stores its normal spring's energy; counting only touching pairs would put that
        // energy into the first change and the budget's error near -1.
        if (!C.touching[k] && !(delta > 0)) continue;
        const double kn = cp.young_c * 2 * ri * rj / (ri + rj);
        const double kt = cp.alpha_t * kn;
        e += 0.5 * kn * delta * delta + 0.5 * C.ft_of(k).squaredNorm() / kt;
        if (rolling) e += 0.5 * C.mr_of(k).squaredNorm() / (cp.alpha_r * ri * rj * kt);
    }
    return e;
}

double mean_stress(const Scene& s) {
    return s.stress().trace() / 3.0;
}

double deviator_stress(const Scene& s) {
    const Mat3 sig = s.stress();
    return sig(0, 0) - 0.5 * (sig(1, 1) + sig(2, 2));
}

double inertial_number(const Scene& s, double strain_rate) {
    double d = 0;
    for (double r : s.particles.radius) d += 2 * r;
    d /= static_cast<double>(s.particles.size());
    const double p = mean_stress(s);
    if (!(p > 0)) return 0.0;
    return std::abs(strain_rate) * d *
           std::sqrt(s.integrator_params().density * s.integrator_params().density_scale / p);
}

void start_energy_budget(Scene& s) {
    s.energy = EnergyLedger{};
    s.energy.initial_elastic = elastic_energy(s);
    s.energy.initial_kinetic = kinetic_energy(s);
}

EnergyBudget energy_budget(const Scene& s) {
    EnergyBudget b;
    const auto& l = s.energy;
    b.boundary_work = l.boundary_work;
    b.elastic = elastic_energy(s);
    b.kinetic = kinetic_energy(s);
    b.elastic_change = b.elastic - l.initial_elastic;
    b.kinetic_change = b.kinetic - l.initial_kinetic;
    b.dissipated = l.damping + l.sliding + l.rolling + l.broken;
    const double scale =
        std::max({std::abs(b.boundary_work), b.dissipated, std::abs(b.elastic_change), 1e-300});
    b.relative_error =
        (b.boundary_work - b.elastic_change - b.kinetic_change - b.dissipated) / scale;
    return b;
}

} // namespace vsl
