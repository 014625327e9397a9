#pragma once
// Parameters of the contact law of Sibille et al. (2021), section 2, with Table 1's calibration
// as defaults. One set per scene: the paper uses a single material.
#include <string>
#include <vector>

namespace vsl {

struct ContactParams {
    double young_c = 500e6;      ///< Ec, Pa (Eq. 9, Table 1)
    double alpha_t = 0.30;       ///< kt / kn (Eq. 9)
    double alpha_r = 5.00;       ///< kr = alpha_r R1 R2 kt (Eq. 9); 0 turns rolling off
    double mu_min = 0.35;        ///< Eq. 4
    double mu_max = 1.22;        ///< Eq. 4; mu = mu_max at nil contact stress
    double sigma_c_ref = 167e3;  ///< sigma_c^R, Pa (Eq. 4): 100 kPa / (1 - 0.4)
    double eta_r = 0.25;         ///< rolling friction coefficient (Eq. 8); 0 turns rolling off
    double sigma_adhesion = 0.0; ///< sigma_A, Pa (Eq. 10); 0 turns adhesion off
    /// When set, mu = constant_mu for every contact instead of Eq. 4 (sample preparation phases,
    /// or a calibration with constant friction).
    bool use_constant_mu = false;
    /// When set, an adhesive contact loses its bond (both forces of Eq. 10) the first time it
    /// slides (its tangential force at the limit of Eq. 12), as YADE's CohFrictMat with
    /// fragile = True does; a contact that opens and forms again is bonded again. Unset, the
    /// bond holds until Eq. 11 opens the contact (the paper's text read literally).
    bool adhesion_lost_at_slip = false;
    double constant_mu = 0.5;

    bool rolling() const { return alpha_r > 0 && eta_r > 0; }
    bool stress_dependent_friction() const { return !use_constant_mu && mu_min != mu_max; }
    bool adhesion() const { return sigma_adhesion > 0; }
    /// Whether contacts keep a bond state (adhesion on, lost at the first slip).
    bool fragile_bonds() const { return adhesion() && adhesion_lost_at_slip; }
    /// mu for constant-friction kernels (Eq. 4 reduces to mu_max = mu_min when they are equal).
    double constant_friction() const { return use_constant_mu ? constant_mu : mu_min; }

    /// Every problem with the values, each naming the field and the allowed range.
    std::vector<std::string> validate() const;
};

/// Per-scene settings of the integrator and the neighbour search.
struct IntegratorParams {
    double density = 2650.0;    ///< grain density, kg/m^3
    double damping = 0.2;       ///< Cundall local non-viscous damping coefficient, in [0, 1)
    double density_scale = 1.0; ///< multiplies masses and inertias (quasi-static speed-up), >= 1
    double dt_safety = 0.95;    ///< time step = dt_safety * critical estimate, in (0, 1]
    double fixed_dt = 0.0;      ///< if > 0, used instead of the estimate
    double skin_factor = 0.3;   ///< Verlet skin as a fraction of the mean radius
    int threads = 1;            ///< OpenMP threads; results do not depend on it
    double rotational_inertia_scale = 1.0; ///< multiplies the moments of inertia alone, >= 1

    std::vector<std::string> validate() const;
};

} // namespace vsl
