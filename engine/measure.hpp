#pragma once
// Measurements on a scene: stress and strain invariants, packing state, connectivity,
// equilibrium indicators and the energy budget. Read-only; called between steps.
#include "engine/scene.hpp"

namespace vsl {

struct Connectivity {
    std::size_t contacts = 0; ///< touching contacts
    double z = 0;             ///< coordination number 2 C / N
    double z_m = 0;           ///< mechanical coordination (Thornton 2000): rattlers (0 or 1
                              ///< contact) left out, (2 C - N1) / (N - N0 - N1)
};

/// The contact network's make-up, for comparing preparation protocols (docs/protocol.md).
struct Microstructure {
    double rattlers = 0;        ///< fraction of spheres without a contact (N0 / N)
    double single_contact = 0;  ///< fraction of spheres with exactly one (N1 / N)
    double strong_contacts = 0; ///< fraction of contacts whose normal force exceeds the mean
    /// Fabric anisotropy a_c = (15/2) sqrt(3/2 F':F'), F' the deviator of the fabric tensor
    /// F = <n n> over the touching contacts (Rothenburg & Bathurst 1989: for an axisymmetric
    /// fabric, a_c = (15/2)(F_11 - F_33)); 0 for an isotropic network.
    double anisotropy = 0;
};

/// The touching contact of largest overlap / R_mean (Eq. 6), for a diagnosis: its spheres and
/// its normal force against the network's mean.
struct DeepestContact {
    double overlap_ratio = 0;        ///< overlap / R_mean
    double r_small = 0, r_large = 0; ///< its spheres' radii, m
    double normal_force = 0;         ///< N (Eq. 1)
    double mean_normal_force = 0;    ///< N, over the touching contacts
    double mean_overlap_ratio = 0;   ///< overlap / R_mean, over the touching contacts
    std::size_t touching = 0;        ///< touching contacts
    std::size_t beyond = 0;          ///< of them, those deeper than `limit` (the argument)
};

struct EnergyBudget {
    double boundary_work = 0;  ///< J, since start_energy_budget
    double elastic = 0;        ///< J, now
    double kinetic = 0;        ///< J, now (fluctuating translation + rotation)
    double elastic_change = 0; ///< J, since start
    double kinetic_change = 0; ///< J, since start
    double dissipated = 0;     ///< J: damping + sliding + rolling + broken contacts
    /// (work - stored change - dissipated) / max(|work|, dissipated, tiny): 0 when balanced.
    double relative_error = 0;
};

double solid_volume(const Scene& s);
double porosity(const Scene& s);
inline double void_ratio(const Scene& s) {
    const double n = porosity(s);
    return n / (1 - n);
}
Connectivity connectivity(const Scene& s);
Microstructure microstructure(const Scene& s);
/// Mean |net force| on particles over mean |contact force| (0 at perfect equilibrium).
double unbalanced_force_ratio(const Scene& s);
/// The deepest contact (overlap / R_mean, Eq. 6), the network's mean overlap and force, and how
/// many contacts are deeper than `limit` R_mean.
DeepestContact deepest_contact(const Scene& s, double limit);
double kinetic_energy(const Scene& s);
double elastic_energy(const Scene& s);
/// Mean pressure p = tr(sigma)/3 and deviator q = s1 - (s2 + s3)/2 in the axes (1 = x).
double mean_stress(const Scene& s);
double deviator_stress(const Scene& s);
/// I = strain_rate * d_mean * sqrt(density / p), the inertial number of the loading.
double inertial_number(const Scene& s, double strain_rate);

/// Starts the energy budget now (zeroes the ledger and records the stored energies).
void start_energy_budget(Scene& s);
EnergyBudget energy_budget(const Scene& s);

} // namespace vsl
