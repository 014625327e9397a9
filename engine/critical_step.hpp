#pragma once
// The critical step of the explicit scheme on the contact network actually being run.
//
// Leapfrog is stable for a linear system while dt < 2 / omega_max, omega_max^2 the largest
// eigenvalue of M^-1/2 K M^-1/2 (K the stiffness of the touching contacts, translations and
// rotations together: the normal spring, the tangential spring with its lever, the rolling
// spring; Eqs. 1, 2, 7 and 9). A per-particle (Gershgorin) bound is exact for two spheres but
// three to six times too low in a packing, where neighbours do not all move against a
// particle; the largest eigenvalue itself is found by Lanczos iterations (Golub & Van Loan,
// Matrix Computations, 4th ed., sec. 10.1), each one pass over the touching contacts.
//
// Contacts that form after an estimate make the network stiffer. By Weyl's inequality the
// largest eigenvalue grows by at most that of the added contacts' matrix, and for a sum of
// two-particle blocks that is at most the largest, over particles, of the sum of the blocks'
// own largest eigenvalues (x^T (sum A_c) x <= sum_c lambda_c (|x_i|^2 + |x_j|^2)). The scene
// adds each contact that forms to that per-particle sum in the step it forms, so the step it
// takes is rigorous for the network it runs, not only for the one of the last estimate.
#include "engine/cell.hpp"
#include "engine/contact_list.hpp"
#include "engine/contact_params.hpp"
#include "engine/particles.hpp"

#include <cstdint>
#include <vector>

namespace vsl {

/// Largest eigenvalue of one contact's mass-scaled stiffness (its two spheres' translations and
/// rotations; levers ai, aj from the centres to the contact point), 1/s^2.
double contact_omega2(const ContactParams& cp, double ri, double rj, double ai, double aj,
                      double inv_mi, double inv_mj, double inv_ii, double inv_ij);

/// A sphere's stiffest first contact: with an equal sphere, centres 2 r apart.
double lone_contact_omega2(const ContactParams& cp, double r, double inv_m, double inv_i);

struct NetworkOmega2 {
    double value = 0;   ///< upper estimate: largest Ritz value plus its residual
    double ritz = 0;    ///< largest Ritz value (a lower bound of the eigenvalue)
    int iterations = 0; ///< Lanczos steps taken (each one pass over the contacts)
    std::size_t contacts = 0;
};

/// Largest eigenvalue of the touching network's mass-scaled stiffness, by Lanczos until the
/// residual of the largest Ritz pair is below rel_tol of it or max_iterations are done.
///
/// The start is a fixed pseudo-random vector (the same for any thread count), or, with `warm`
/// (six values per sphere: the last estimate's largest Ritz vector), the sum of the two at equal
/// norms. The warm half makes a network that changed little since converge in about half the
/// iterations (7 instead of 14 on the drained 1000-sphere test); the random half keeps every
/// mode in the start, so that a stiffest mode that formed since is found: warm alone took 4
/// iterations but gave up to 2.8 % less than the cold estimate in 13 of 1352 estimates, the sum
/// at most 0.66 % (docs/time_step.md). With `ritz_vector`, the largest Ritz vector is returned
/// in it, the next estimate's warm start.
struct LanczosStart {
    const std::vector<double>* warm = nullptr;
    std::vector<double>* ritz_vector = nullptr;
    /// The pairs whose springs count (one flag per pair; pairs apart count with the levers of
    /// their gap); the touching ones when null.
    const std::vector<std::uint8_t>* springs = nullptr;
};
NetworkOmega2 network_omega2(const Particles& p, const ContactList& c, const Cell& cell,
                             const ContactParams& cp, const LanczosStart& start = {},
                             int max_iterations = 60, double rel_tol = 1e-3);

/// The factor on the moments of inertia that makes the network's stiffest rotational mode no
/// faster than its stiffest translational one: lambda_max of the rotations alone (translations
/// held) over lambda_max of the translations alone (rotations held), at least 1 (1 without
/// contacts), both by Lanczos from the fixed start. With Table 1's law the rolling spring of
/// Eq. 9 (k_r = alpha_r R1 R2 k_t, alpha_r = 5) makes rotations about 13 times stiffer than
/// translations in a dense packing, and the step 3.7 times shorter than the translations need.
double rotational_inertia_balance(const Particles& p, const ContactList& c, const Cell& cell,
                                  const ContactParams& cp);

/// What the scene keeps between estimates (saved with checkpoints: a resumed run takes the
/// same steps).
struct StepEstimate {
    double network = 0;         ///< NetworkOmega2::value at the last estimate, 1/s^2
    double floor = 0;           ///< largest lone_contact_omega2 over the spheres, 1/s^2
    std::vector<double> added;  ///< per sphere: sum of contact_omega2 of contacts formed since
    double added_max = 0;       ///< the largest of `added`
    std::uint64_t touching = 0; ///< touching contacts at the last estimate
    std::int64_t step = 0;      ///< the scene's step count at the last estimate
    int iterations = 0;         ///< of the last estimate
    std::vector<double> ritz;   ///< the last estimate's largest Ritz vector (the next one's start)

    /// Bound on omega_max^2 of the network now.
    double omega2() const;
};

} // namespace vsl
