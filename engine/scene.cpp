#include "engine/scene.hpp"

#include "engine/contact_kernel.hpp"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <stdexcept>

namespace vsl {

namespace {

using KernelFn = ContactBlockSums (*)(const ContactStep&, std::size_t, std::size_t);

template <int Lanes, int Bits>
constexpr KernelFn kernel_for() {
    return &ContactKernel<Lanes>::template block<(Bits & 1) != 0, (Bits & 2) != 0, (Bits & 4) != 0,
                                                 (Bits & 8) != 0>;
}

template <int Lanes, int... Bits>
constexpr std::array<KernelFn, sizeof...(Bits)> make_table(std::integer_sequence<int, Bits...>) {
    return {kernel_for<Lanes, Bits>()...};
}

// All 16 feature combinations: rolling (1), Eq. 4 (2), adhesion (4), energy tracking (8).
constexpr auto base_kernels =
    make_table<VSL_KERNEL_BASE_LANES>(std::make_integer_sequence<int, 16>{});
#ifdef VSL_HAVE_AVX2_KERNEL
constexpr auto avx2_kernels = make_table<4>(std::make_integer_sequence<int, 16>{});
constexpr auto avx512_kernels = make_table<8>(std::make_integer_sequence<int, 16>{});
#endif

using MotionFn = ParticleBlockSums (*)(const MotionStep&, std::size_t, std::size_t);
template <int Lanes>
constexpr std::array<MotionFn, 2> motion_table() {
    return {&MotionKernel<Lanes>::template update<false>,
            &MotionKernel<Lanes>::template update<true>};
}

/// The widest instruction set the CPU runs, or no wider than VSL_SIMD asks: "base" (the
/// build's own), "avx2" or "avx512": 0, 1 or 2. All give the same bits; the switch is there
/// to show it.
#ifdef VSL_HAVE_AVX2_KERNEL
int simd_level() {
    const char* simd = std::getenv("VSL_SIMD");
    const std::string cap = simd ? simd : "";
    if (cap != "base" && cap != "avx2" && __builtin_cpu_supports("avx512f") &&
        __builtin_cpu_supports("avx512dq"))
        return 2;
    if (cap != "base" && __builtin_cpu_supports("avx2")) return 1;
    return 0;
}
#endif

/// The kernels of one instruction set: the contact law for each feature combination and the
/// particle update without and with energy tracking.
struct KernelSet {
    const std::array<KernelFn, 16>& contact;
    std::array<MotionFn, 2> motion;
    int level;
};

KernelSet kernels_for_cpu() {
#ifdef VSL_HAVE_AVX2_KERNEL
    switch (simd_level()) {
    case 2:
        return {avx512_kernels, motion_table<8>(), 2};
    case 1:
        return {avx2_kernels, motion_table<4>(), 1};
    }
#endif
    return {base_kernels, motion_table<VSL_KERNEL_BASE_LANES>(), 0};
}

std::string join(const std::vector<std::string>& v) {
    std::string s;
    for (const auto& e : v) s += (s.empty() ? "" : "; ") + e;
    return s;
}

} // namespace

Scene::Scene(const Cell& c, std::vector<Vec3> positions, std::vector<double> radii,
             const ContactParams& contact, const IntegratorParams& integrator)
    : cell(c), contact_(contact), integrator_(integrator) {
    if (positions.size() != radii.size())
        throw std::invalid_argument("positions and radii must have the same length");
    if (positions.empty()) throw std::invalid_argument("a scene needs at least one sphere");
    if (!(cell.volume() > 0))
        throw std::invalid_argument("cell: H must have a positive determinant");
    particles.resize(radii.size());
    particles.pos = std::move(positions);
    particles.radius = std::move(radii);
    for (std::size_t k = 0; k < particles.size(); ++k) {
        if (!(particles.radius[k] > 0) || !std::isfinite(particles.radius[k]))
            throw std::invalid_argument("radius[" + std::to_string(k) + "] must be > 0");
        if (!particles.pos[k].allFinite())
            throw std::invalid_argument("position[" + std::to_string(k) + "] must be finite");
    }
    check_inputs();
    double sum_r = 0;
    for (double r : particles.radius) {
        r_max_ = std::max(r_max_, r);
        sum_r += r;
    }
    skin_ = integrator_.skin_factor * sum_r / static_cast<double>(particles.size());
    particles.set_masses(integrator_.density, integrator_.density_scale,
                         integrator_.rotational_inertia_scale);
    select_kernel();
    update_neighbours(true);
}

void Scene::check_inputs() const {
    auto problems = contact_.validate();
    for (auto& p : integrator_.validate()) problems.push_back(p);
    if (!problems.empty()) throw std::invalid_argument(join(problems));
}

void Scene::select_kernel() {
    const int bits = (contact_.rolling() ? 1 : 0) | (contact_.stress_dependent_friction() ? 2 : 0) |
                     (contact_.adhesion() ? 4 : 0) | (track_energy_ ? 8 : 0);
    const KernelSet set = kernels_for_cpu();
    kernel_ = set.contact[bits];
    motion_ = set.motion[track_energy_ ? 1 : 0];
    kernel_level_ = set.level;
}

const char* Scene::kernel_isa() const {
    static constexpr const char* names[3] = {"base", "avx2", "avx512"};
    return names[kernel_level_];
}

void Scene::set_contact_params(const ContactParams& p) {
    const bool had_rolling = contact_.rolling();
    contact_ = p;
    check_inputs();
    select_kernel();
    if (contact_.rolling() && !had_rolling) contacts.clear_rolling_history();
    size_bond_states();
    refresh_time_step();
}

void Scene::size_bond_states() {
    // Every bond starts whole when fragile bonds are switched on; sigma_A changing keeps them.
    if (!contact_.fragile_bonds())
        contacts.bond_lost.clear();
    else if (contacts.bond_lost.size() != contacts.size())
        contacts.bond_lost.assign(contacts.size(), 0);
}

void Scene::set_integrator_params(const IntegratorParams& p) {
    const bool masses_change = p.density != integrator_.density ||
                               p.density_scale != integrator_.density_scale ||
                               p.rotational_inertia_scale != integrator_.rotational_inertia_scale;
    integrator_ = p;
    check_inputs();
    if (masses_change)
        particles.set_masses(integrator_.density, integrator_.density_scale,
                             integrator_.rotational_inertia_scale);
    refresh_time_step();
}

void Scene::step() {
    update_neighbours();
    compute_step_forces();
    apply_controller();
    integrate();
    // The step changes between steps only, so that a contact's tangential increment (Eq. 2)
    // and the particles' move of one step use the same dt.
    if (guard_grew_ && estimate_is_stale())
        refresh_time_step();
    else if (guard_grew_ || dt_ < target_dt())
        set_dt_from_estimate();
}

void Scene::compute_step_forces() {
    run_contact_kernel(true);
    guard_formed_contacts();
}

void Scene::compute_forces() {
    run_contact_kernel(false);
    guard_formed_contacts();
}

void Scene::run_contact_kernel(bool skip_by_deadline) {
    ContactList& C = contacts;
    const auto shifts = cell.shift_vectors();
    auto& blocks = contact_blocks_;
    const std::size_t nb = block_count(C.size());
    // The cost of a block, for the threads' shares: its touching contacts (the law), and a
    // little for its pairs apart (mostly skipped by their deadlines). Counts that change only
    // when contacts form or open keep the shares, and so each thread's data, from moving
    // between threads step after step, which costs more than a small imbalance when the
    // threads' CPUs are far apart.
    auto& cost = contact_cost_;
    cost.resize(nb);
    for (std::size_t b = 0; b < nb; ++b) cost[b] = C.slot_count[b] + 0.2 * C.apart_count[b];
    blocks.assign(nb, ContactBlockSums{});
    // Contacts that form are listed here, block b in its own range of pairs, so that the
    // gather's lists of touching pairs can take them in after the pass.
    formed_.resize(C.size());

    ContactStep u;
    u.vel_grad = cell.vel_grad;
    u.dt = dt_;
    u.params = &contact_;
    u.pos = particles.pos.data();
    u.vel = particles.vel.data();
    u.angvel = particles.angvel.data();
    u.radius = particles.radius.data();
    u.shifts = shifts.data();
    u.contacts = &C;
    u.formed = formed_.data();
    u.skip_by_deadline = skip_by_deadline;
    u.last_move = last_move_;
    u.moved_sum = moved_sum_;
    u.affine_sum_exp = std::exp(affine_sum_);
    const Kernel kernel = kernel_;
    for_blocks(
        C.size(), integrator_.threads,
        [&](std::size_t b, std::size_t begin, std::size_t) { blocks[b] = kernel(u, b, begin); },
        &cost, &contact_balance_);

    StepSums sums;
    for (const auto& b : blocks) {
        for (std::size_t k = 0; k < b.formed; ++k) C.add_touching(formed_[b.begin + k]);
        sums.stress_sum += b.stress;
        sums.max_overlap_ratio = std::max(sums.max_overlap_ratio, b.max_overlap);
        energy.sliding += b.sliding;
        energy.rolling += b.rolling;
        energy.broken += b.broken;
    }
    sums_ = sums;
}

void Scene::apply_controller() {
    if (!controller.enabled) return;
    const bool shear_servo = controller.has_shear_stress_servo();
    const bool refresh =
        controller.has_stress_servo() &&
        (stiffness_step_ < 0 || step_count - stiffness_step_ >= controller.stiffness_every);
    if (refresh) {
        stiffness_cache_ = affine_stiffness();
        stiffness_step_ = step_count;
    }
    // A stage that turns a shear component to stress control gets its modulus at once.
    if (shear_servo && (refresh || shear_moduli_cache_.isZero()))
        shear_moduli_cache_ = affine_shear_moduli();
    const Mat3 sigma = stress();
    const Vec3 rates = controller.rates(sigma.diagonal(), stiffness_cache_, time, dt_);
    for (int a = 0; a < 3; ++a) cell.vel_grad(a, a) = -rates[a];
    if (!controller.drive_shear) return;
    Vec3 tau;
    for (int k = 0; k < 3; ++k) {
        const int i = shear_axes[k][0], j = shear_axes[k][1];
        tau[k] = 0.5 * (sigma(i, j) + sigma(j, i));
    }
    const Vec3 gamma_rates = controller.shear_rates(tau, shear_moduli_cache_, time, dt_);
    for (int k = 0; k < 3; ++k) {
        const int i = shear_axes[k][0], j = shear_axes[k][1];
        cell.vel_grad(j, i) = -gamma_rates[k];
        cell.vel_grad(i, j) = 0;
    }
}

namespace {

/// Calls f(dist^2, n^2 (componentwise), kn, kt) for every touching contact: the springs that
/// the affine estimates of the controller sum.
template <class F>
void for_each_spring(const Particles& P, const ContactList& C, const Cell& cell,
                     const ContactParams& cp, F&& f) {
    const auto shifts = cell.shift_vectors();
    for (std::size_t c = 0; c < C.size(); ++c) {
        if (!C.touching[c]) continue;
        const Index i = C.i[c], j = C.j[c];
        const double ri = P.radius[i], rj = P.radius[j];
        const Vec3 d = P.pos[j] - P.pos[i] + shifts[C.shift[c]];
        const double dist2 = d.squaredNorm();
        const Vec3 n2 = (d.array() * d.array() / dist2).matrix();
        const double kn = cp.young_c * 2.0 * ri * rj / (ri + rj);
        f(dist2, n2, kn, cp.alpha_t * kn);
    }
}

} // namespace

Mat3 Scene::affine_stiffness() const {
    // C_ab = (1/V) sum_c dist^2 [(kn - kt) n_a^2 n_b^2 + kt delta_ab n_a^2]: the stress response
    // of the touching contacts to a homogeneous principal strain increment.
    Mat3 k = Mat3::Zero();
    for_each_spring(particles, contacts, cell, contact_,
                    [&](double dist2, const Vec3& n2, double kn, double kt) {
                        k.noalias() += dist2 * (kn - kt) * n2 * n2.transpose();
                        k.diagonal() += dist2 * kt * n2;
                    });
    return k / cell.volume();
}

Vec3 Scene::affine_shear_moduli() const {
    // G_ij = (1/V) sum_c dist^2 [(kn - kt) n_i^2 n_j^2 + kt (n_i^2 + n_j^2) / 4]: the symmetric
    // shear stress response of the touching contacts to a homogeneous increment of gamma_ij
    // (eps_ij = eps_ji = gamma_ij / 2), as affine_stiffness is to the normal ones.
    Vec3 g = Vec3::Zero();
    for_each_spring(particles, contacts, cell, contact_,
                    [&](double dist2, const Vec3& n2, double kn, double kt) {
                        for (int k = 0; k < 3; ++k) {
                            const double a = n2[shear_axes[k][0]], b = n2[shear_axes[k][1]];
                            g[k] += dist2 * ((kn - kt) * a * b + 0.25 * kt * (a + b));
                        }
                    });
    return g / cell.volume();
}

void Scene::integrate() {
    Particles& P = particles;
    ContactList& C = contacts;
    const bool compact = C.touching_list_valid;
    const Mat3 L = cell.vel_grad;
    const double dt = dt_;
    const bool energy_on = track_energy_;
    // The homogeneous part of the motion over the step, x -> M x with M = exp(dt L) (third-order
    // series): det M = exp(dt tr L), so an isochoric path (tr L = 0) keeps the volume to rounding,
    // and particles without fluctuating velocity stay exactly affine (H -> M H as well).
    const Mat3 ldt = dt * L;
    const Mat3 affine = Mat3::Identity() + ldt + 0.5 * ldt * ldt + (1.0 / 6.0) * ldt * ldt * ldt;
    auto& blocks = particle_blocks_;
    blocks.assign(block_count(P.size(), particle_block_size), ParticleBlockSums{});
    static constexpr double side_sign[2] = {1.0, -1.0};

    MotionStep u;
    for (int r = 0; r < 3; ++r)
        for (int q = 0; q < 3; ++q) {
            u.l[r][q] = L(r, q);
            u.m[r][q] = affine(r, q);
        }
    u.h = dt;
    u.damping = integrator_.damping;
    u.pos = P.pos.data()->data();
    u.vel = P.vel.data()->data();
    u.angvel = P.angvel.data()->data();
    u.drift = P.drift.data()->data();
    u.force = P.force.data()->data();
    u.torque = P.torque.data()->data();
    u.inv_mass = P.inv_mass.data();
    u.inv_inertia = P.inv_inertia.data();
    const Motion motion = motion_;

    for_blocks(
        P.size(), integrator_.threads,
        [&](std::size_t b, std::size_t begin, std::size_t end) {
            const bool full_list = !compact;
            const double* const out = C.outputs.data();
            const Index* const adj_start = C.adj_start.data();
            const Index* const adj = C.adj.data();
            const std::uint8_t* const touching = C.touching.data();
            Index* const touching_adj = C.touching_adj.data();
            Index* const touching_out = C.touching_out.data();
            Index* const touching_count = C.touching_count.data();
            Index* const touching_pos = C.touching_pos.data();
            double* const force_p = P.force.data()->data();
            double* const torque_p = P.torque.data()->data();
            for (std::size_t p = begin; p < end; ++p) {
                // Gather in a fixed order: bit-identical sums whatever the thread count.
                double f[3] = {0, 0, 0}, t[3] = {0, 0, 0};
                // Entry o: the pair's outputs at o >> 1, this particle its j side when o & 1.
                // The sides come in no predictable order, so the side picks by index, not by a
                // branch: f - x is f + (-1 x) exactly in IEEE arithmetic, signed zeros
                // included.
                auto add = [&](Index o) {
                    const Index side = o & 1;
                    const double sign = side_sign[side];
                    constexpr std::size_t row = output_row_stride;
                    const double* fc = out + (o >> 1) + row * out_force;
                    const double* tc = out + (o >> 1) +
                                       row * (out_torque_i + (out_torque_j - out_torque_i) * side);
                    for (int a = 0; a < 3; ++a) {
                        f[a] += sign * fc[row * a];
                        t[a] += tc[row * a];
                    }
                };
                const Index first = adj_start[p];
                if (!full_list) {
                    const Index last = first + touching_count[p];
                    for (Index k = first; k < last; ++k) add(touching_out[k]);
                } else {
                    // All pairs, and the list of the touching ones for the next steps.
                    Index kept = first;
                    for (Index k = first; k < adj_start[p + 1]; ++k) {
                        const Index e = adj[k];
                        const Index o = C.out_entry(e);
                        add(o);
                        touching_adj[kept] = e;
                        touching_out[kept] = o;
                        touching_pos[e] = touching[e >> 1] ? kept : -1;
                        kept += touching[e >> 1];
                    }
                    touching_count[p] = kept - first;
                }
                for (int a = 0; a < 3; ++a) {
                    force_p[3 * p + a] = f[a];
                    torque_p[3 * p + a] = t[a];
                }
            }
            blocks[b] = motion(u, begin, end);
        },
        nullptr, &particle_balance_, particle_block_size);

    double max_drift2 = 0, max_move2 = 0;
    for (const auto& b : blocks) {
        max_drift2 = std::max(max_drift2, b.max_drift2);
        max_move2 = std::max(max_move2, b.max_move2);
        energy.damping += b.damping;
        energy.boundary_work += b.kinetic_work;
    }
    if (energy_on) add_boundary_work(L, dt);
    C.touching_list_valid = true;
    max_drift_ = std::sqrt(max_drift2);
    last_move_ = std::sqrt(max_move2);
    moved_sum_ += last_move_;
    affine_sum_ += (affine - Mat3::Identity()).norm();
    cell.h = affine * cell.h;
    time += dt;
    ++step_count;
}

void Scene::add_boundary_work(const Mat3& L, double dt) {
    const Mat3& stress_sum = sums_.stress_sum;
    energy.boundary_work -= dt * stress_sum.cwiseProduct(L).sum();
    if (energy.work_dt > 0) // the last step's left point made a trapezoid
        energy.boundary_work -=
            0.5 * energy.work_dt *
            (stress_sum - energy.work_stress).cwiseProduct(energy.work_grad).sum();
    energy.work_stress = stress_sum;
    energy.work_grad = L;
    energy.work_dt = dt;
}

} // namespace vsl
