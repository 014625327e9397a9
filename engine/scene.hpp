#pragma once
// A scene: spheres in a periodic deformable cell with the contact law of Sibille et al. (2021).
// One step runs a fixed sequence (after LAMMPS' Verlet::run, Scene::step): neighbour check ->
// contact forces -> controller (which sets the velocity gradient from the stress just computed)
// -> integration -> cell update -> time step guard (time_step.cpp).
#include "engine/cell.hpp"
#include "engine/contact_list.hpp"
#include "engine/contact_params.hpp"
#include "engine/controller.hpp"
#include "engine/critical_step.hpp"
#include "engine/particles.hpp"
#include "engine/rng.hpp"

#include <algorithm>
#include <cstdint>
#include <string>
#include <vector>

namespace vsl {

/// Cumulative energy terms since the start of the scene (J). Elastic and kinetic energies are
/// state functions and are measured, not accumulated.
struct EnergyLedger {
    double boundary_work = 0;   ///< work of the cell on the sample (stress power, incl. kinetic)
    double damping = 0;         ///< dissipated by local damping
    double sliding = 0;         ///< dissipated by Coulomb sliding (Eq. 3 / Eq. 12)
    double rolling = 0;         ///< dissipated by rolling plasticity (Eq. 8)
    double broken = 0;          ///< elastic energy lost when contacts open or adhesive bonds break
    double initial_elastic = 0; ///< stored energies when the budget was started
    double initial_kinetic = 0;
    // The last step's stress sum, velocity gradient and step, for the trapezoidal boundary work:
    // the step's work is dt (S_k + S_k+1) : L_k / 2, S_k+1 known one step later. The left-point
    // rule alone (S_k : L_k) is off by dt dS : L / 2 a step, of one sign while the stress
    // follows the strain: it cancels in a monotonic test but adds up over the cycles of a cyclic
    // one (a 60-cycle undrained test broke its 5 % balance at cycle 26, at cycle 39 with a step
    // 0.7/0.9 as long: the error grew with dt x cycles).
    Mat3 work_stress = Mat3::Zero();
    Mat3 work_grad = Mat3::Zero();
    double work_dt = 0; ///< 0: no step yet since the budget started
};

/// What the last force computation saw, kept for measurements and the controller.
struct StepSums {
    Mat3 stress_sum = Mat3::Zero(); ///< sum over contacts of f (on j) (x) branch, N m
    double max_overlap_ratio = 0;   ///< max over contacts of overlap / R_mean (Eq. 6)
};

/// Per-block partial results of the contact and particle passes, combined in block order.
struct ContactBlockSums {
    Mat3 stress = Mat3::Zero();
    double max_overlap = 0, sliding = 0, rolling = 0, broken = 0;
    std::size_t begin = 0;  ///< first pair of the block
    std::size_t formed = 0; ///< contacts that formed, listed in Scene::formed_ from begin
};
struct ParticleBlockSums {
    double max_drift2 = 0, max_move2 = 0, damping = 0, kinetic_work = 0;
};

/// What the contact kernel needs of the scene for one force computation, built by
/// Scene::run_contact_kernel: the kernel sees these and nothing else of the scene. It writes the
/// contact list (touching flags, slots, history, outputs, the deadlines of the pairs apart) and
/// the formed pairs; the block sums it returns are combined by the scene.
struct ContactStep {
    Mat3 vel_grad;
    double dt;
    const ContactParams* params;
    const Vec3 *pos, *vel, *angvel;
    const double* radius;
    const Vec3* shifts; ///< Cell::shift_vectors, by shift index
    ContactList* contacts;
    Index* formed;         ///< contacts that formed, block b from its first pair (ContactBlockSums)
    bool skip_by_deadline; ///< whether pairs apart whose deadlines have not passed are skipped
    double last_move;      ///< the largest fluctuating displacement of the last step
    double moved_sum;      ///< D and exp(A), the sums that the deadlines bound (Scene)
    double affine_sum_exp;
};

/// What the particle update of one step needs (Scene::integrate): the velocity gradient, the
/// affine map of the step, and the particle arrays as plain doubles (x, y, z per particle).
struct MotionStep {
    double l[3][3], m[3][3];
    double h, damping;
    double *pos, *vel, *angvel, *drift;
    const double *force, *torque, *inv_mass, *inv_inertia;
};

class Scene {
  public:
    Scene() = default;
    /// Builds a scene from a cell and spheres (positions inside the cell). Throws
    /// std::invalid_argument naming the field when the inputs are invalid.
    Scene(const Cell& cell, std::vector<Vec3> positions, std::vector<double> radii,
          const ContactParams& contact, const IntegratorParams& integrator);

    // ---- the step sequence ----
    void step();
    void run(std::int64_t steps) {
        for (std::int64_t k = 0; k < steps; ++k) step();
    }
    // Stages, public so that tests can drive kinematics by hand. A caller that moves spheres
    // or changes H by hand must call update_neighbours(true) before the next step(): the pair
    // list and the deadlines of the pairs apart count only the motion integrate() made.
    void apply_controller();
    void update_neighbours(bool force = false);
    /// Contact forces over all pairs (for a caller that may have moved spheres by hand).
    void compute_forces();
    /// Contact forces as step() computes them: pairs apart whose deadlines have not passed are
    /// skipped, which holds only if every motion since went through integrate().
    void compute_step_forces();
    void integrate();

    // ---- settings that may change during a run ----
    void set_contact_params(const ContactParams& p);
    void set_integrator_params(const IntegratorParams& p);
    void set_track_energy(bool on) {
        track_energy_ = on;
        select_kernel();
    }
    const ContactParams& contact_params() const { return contact_; }
    const IntegratorParams& integrator_params() const { return integrator_; }
    /// The threads of the next steps. No result depends on it (parallel.hpp: blocks and their
    /// sums do not follow the thread count), so it may change between any two steps.
    void set_threads(int n) { integrator_.threads = std::clamp(n, 1, 1024); }
    bool track_energy() const { return track_energy_; }

    // ---- time step ----
    /// The largest fixed step that stays bounded over 20 000 steps of loading was 0.90 to 1.10
    /// of the network's lowest linear limit 2 / omega_max along the loading, over the cases of
    /// `vsl study stability` and the Catch2 packings (contacts that open, close and slide, the
    /// damping and the cell's motion are not in the linear limit): 0.85 of the limit is never
    /// above and at least 0.77 of that step; the default dt_safety (0.95) puts the step at 0.78
    /// to 0.90 of it (docs/time_step.md).
    static constexpr double nonlinear_margin = 0.85;
    /// Critical step of the explicit scheme for translation and rotation on the current contact
    /// network (critical_step.hpp, time_step.cpp): the linear limit times nonlinear_margin.
    double critical_time_step() const { return nonlinear_margin * linear_critical_time_step(); }
    /// 2 / omega_max of the linearised network (exact for two spheres).
    double linear_critical_time_step() const;
    double dt() const { return dt_; }
    /// Estimates the network's critical step anew and sets dt from it.
    void refresh_time_step();
    const StepEstimate& step_estimate() const { return step_estimate_; }

    // ---- state, public for measurements, jobs and checkpoints ----
    Particles particles;
    Cell cell;
    ContactList contacts;
    CellController controller;
    EnergyLedger energy;
    Rng rng;
    double time = 0;
    std::int64_t step_count = 0;
    std::int64_t rebuild_count = 0;

    const StepSums& sums() const { return sums_; }
    /// Contact (Love-Weber) stress tensor of the last force computation, Pa, compression-positive.
    Mat3 stress() const { return sums_.stress_sum / cell.volume(); }
    /// Affine stiffness C_ab = d sigma_aa / d eps_bb (controller's estimate), Pa.
    Mat3 affine_stiffness() const;
    /// Affine shear moduli G_ij = d sigma_ij / d gamma_ij (23, 13, 12; the shear servo's
    /// estimate), Pa.
    Vec3 affine_shear_moduli() const;
    double skin() const { return skin_; }
    double max_radius() const { return r_max_; }

    /// The instruction set of the kernels the scene runs: "base" (the build's own), "avx2" or
    /// "avx512" (VSL_SIMD and the CPU decide, see scene.cpp).
    const char* kernel_isa() const;

    /// Serialisation hooks (checkpoint.cpp) need the private derived state.
    friend struct SceneAccess;

  private:
    void select_kernel();
    /// Sizes or clears the contacts' bond states for the contact law (ContactList::bond_lost).
    void size_bond_states();
    void check_inputs() const;
    /// The contact kernel over all blocks of pairs, and the sums of its blocks in block order.
    void run_contact_kernel(bool skip_by_deadline);
    /// ContactList::estimated at an estimate: the touching pairs and those about to touch.
    void mark_estimated_springs();
    /// At a neighbour rebuild: a new estimate when the network has changed enough, else the
    /// step of the last one with the contacts formed since.
    void refresh_time_step_at_rebuild();
    /// Adds the contacts that formed in the last force computation to the step's guard.
    void guard_formed_contacts();
    void set_dt_from_estimate();
    /// The step's stress power to the energy ledger (trapezoidal, EnergyLedger::work_stress).
    void add_boundary_work(const Mat3& L, double dt);
    /// dt_safety x critical_time_step(), or the fixed step: what dt rises to.
    double target_dt() const;
    bool estimate_is_stale() const;

    ContactParams contact_;
    IntegratorParams integrator_;
    bool track_energy_ = false;
    double dt_ = 0;
    StepEstimate step_estimate_;
    bool guard_grew_ = false; ///< a contact formed: dt is set again at the end of the step
    double skin_ = 0;
    double r_max_ = 0;
    Mat3 h_at_build_ = Mat3::Identity();
    double max_drift_ = 0; ///< largest fluctuating displacement since the last rebuild
    // Two sums over the steps, never decreasing, that bound how far any pair can have moved:
    // D, the sum of each step's largest fluctuating displacement, and E = exp(A), A the sum of
    // ||M - I||_F over the steps' affine maps M. Between two times, a pair vector d changes by
    // at most 2 exp(dA) dD (each particle's fluctuating moves, carried by the later affine
    // maps) + (exp(dA) - 1) |d| (the affine maps), and exp(dA) - 1 <= dE. A pair apart with
    // gap g = |d| - r_i - r_j therefore cannot touch while dD < g / 6 and dE < g / (2 |d|):
    // then exp(dA) <= 1 + dE < 1.5, and the change is below 3 g / 6 + g / 2 = g.
    double moved_sum_ = 0;
    double affine_sum_ = 0; ///< A (E is computed from it where the kernel needs it)
    double last_move_ = 0;  ///< the largest fluctuating displacement of the last step
    StepSums sums_;
    Mat3 stiffness_cache_ = Mat3::Zero();
    Vec3 shear_moduli_cache_ = Vec3::Zero(); ///< refreshed with stiffness_cache_
    std::int64_t stiffness_step_ = -1;
    std::vector<ContactBlockSums> contact_blocks_;
    std::vector<double> contact_cost_; ///< per block of pairs, for the threads' shares
    std::vector<Index> formed_;
    std::vector<ParticleBlockSums> particle_blocks_;
    RunBalance contact_balance_, particle_balance_; ///< the threads' shares (scheduling only)
    /// The contact kernel for the scene's features, one block of pairs (b, its first pair) a
    /// call, and the particle update, one block of particles [begin, end) a call.
    using Kernel = ContactBlockSums (*)(const ContactStep&, std::size_t, std::size_t);
    Kernel kernel_ = nullptr;
    using Motion = ParticleBlockSums (*)(const MotionStep&, std::size_t, std::size_t);
    Motion motion_ = nullptr;
    int kernel_level_ = 0; ///< 0, 1, 2: base, AVX2, AVX-512
};

} // namespace vsl
