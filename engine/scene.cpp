#include "engine/scene.hpp"

#include "engine/contact_kernel.hpp"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <stdexcept>

namespace vsl {

namespace {

using KernelFn = void (*)(Scene&);

template <int Lanes, int Bits>
constexpr KernelFn kernel_for() {
    return &ContactKernel<Lanes>::template compute_forces<(Bits & 1) != 0, (Bits & 2) != 0,
                                                          (Bits & 4) != 0, (Bits & 8) != 0>;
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
#endif

/// The AVX2 kernels where the CPU has AVX2, unless VSL_SIMD=base asks for the build's own
/// (both give the same bits; the switch is there to show it).
bool use_avx2() {
#ifdef VSL_HAVE_AVX2_KERNEL
    const char* simd = std::getenv("VSL_SIMD");
    if (simd && std::strcmp(simd, "base") == 0) return false;
    return __builtin_cpu_supports("avx2");
#else
    return false;
#endif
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
    particles.set_masses(integrator_.density, integrator_.density_scale);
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
#ifdef VSL_HAVE_AVX2_KERNEL
    if (use_avx2()) {
        kernel_ = avx2_kernels[bits];
        return;
    }
#endif
    kernel_ = base_kernels[bits];
}

void Scene::set_contact_params(const ContactParams& p) {
    const bool had_rolling = contact_.rolling();
    contact_ = p;
    check_inputs();
    select_kernel();
    if (contact_.rolling() && !had_rolling) contacts.mr.assign(contacts.size(), Vec3::Zero());
    contacts.resize_outputs(contact_.rolling());
    refresh_time_step();
}

void Scene::set_integrator_params(const IntegratorParams& p) {
    const bool masses_change =
        p.density != integrator_.density || p.density_scale != integrator_.density_scale;
    integrator_ = p;
    check_inputs();
    if (masses_change) particles.set_masses(integrator_.density, integrator_.density_scale);
    refresh_time_step();
}

void Scene::refresh_time_step() {
    dt_ = integrator_.fixed_dt > 0 ? integrator_.fixed_dt
                                   : integrator_.dt_safety * critical_time_step();
}

void Scene::step() {
    update_neighbours();
    compute_forces();
    apply_controller();
    integrate();
}

void Scene::compute_forces() {
    kernel_(*this);
}

void Scene::apply_controller() {
    if (!controller.enabled) return;
    const bool servo = std::any_of(controller.axes.begin(), controller.axes.end(),
                                   [](const AxisControl& a) { return a.mode == AxisMode::stress; });
    if (servo &&
        (stiffness_step_ < 0 || step_count - stiffness_step_ >= controller.stiffness_every)) {
        stiffness_cache_ = affine_stiffness();
        stiffness_step_ = step_count;
    }
    const Mat3 sigma = stress();
    const Vec3 rates = controller.rates(sigma.diagonal(), stiffness_cache_, time, dt_);
    for (int a = 0; a < 3; ++a) cell.vel_grad(a, a) = -rates[a];
}

Mat3 Scene::affine_stiffness() const {
    // C_ab = (1/V) sum_c dist^2 [(kn - kt) n_a^2 n_b^2 + kt delta_ab n_a^2]: the stress response
    // of the touching contacts to a homogeneous principal strain increment.
    const auto shifts = cell.shift_vectors();
    Mat3 k = Mat3::Zero();
    for (std::size_t c = 0; c < contacts.size(); ++c) {
        if (!contacts.touching[c]) continue;
        const Index i = contacts.i[c], j = contacts.j[c];
        const double ri = particles.radius[i], rj = particles.radius[j];
        const Vec3 d = particles.pos[j] - particles.pos[i] + shifts[contacts.shift[c]];
        const double dist2 = d.squaredNorm();
        const Vec3 n2 = (d.array() * d.array() / dist2).matrix();
        const double kn = contact_.young_c * 2.0 * ri * rj / (ri + rj);
        const double kt = contact_.alpha_t * kn;
        k.noalias() += dist2 * (kn - kt) * n2 * n2.transpose();
        k.diagonal() += dist2 * kt * n2;
    }
    return k / cell.volume();
}

void Scene::integrate() {
    Particles& P = particles;
    ContactList& C = contacts;
    const bool compact = C.touching_list_valid;
    const Mat3 L = cell.vel_grad;
    const double dt = dt_, damp = integrator_.damping;
    const bool energy_on = track_energy_;
    // The homogeneous part of the motion over the step, x -> M x with M = exp(dt L) (third-order
    // series): det M = exp(dt tr L), so an isochoric path (tr L = 0) keeps the volume to rounding,
    // and particles without fluctuating velocity stay exactly affine (H -> M H as well).
    const Mat3 ldt = dt * L;
    const Mat3 affine = Mat3::Identity() + ldt + 0.5 * ldt * ldt + (1.0 / 6.0) * ldt * ldt * ldt;
    auto& blocks = particle_blocks_;
    blocks.assign(block_count(P.size()), ParticleBlockSums{});
    static constexpr double side_sign[2] = {1.0, -1.0};
    const Vec3* const torque[2] = {C.torque_i.data(), C.torque_j.data()};

    for_blocks(
        P.size(), integrator_.threads, [&](std::size_t b, std::size_t begin, std::size_t end) {
            ParticleBlockSums acc;
            for (std::size_t p = begin; p < end; ++p) {
                // Gather in a fixed order: bit-identical sums whatever the thread count.
                Vec3 f = Vec3::Zero(), t = Vec3::Zero();
                // Adjacency entry e: pair e >> 1, this particle its j side when e & 1. The sides
                // come in no predictable order, so the side picks by index, not by a branch:
                // f - x is f + (-1 x) exactly in IEEE arithmetic, signed zeros included.
                auto add = [&](Index e) {
                    const Index c = e >> 1, side = e & 1;
                    f += side_sign[side] * C.force[c];
                    t += torque[side][c];
                };
                const Index first = C.adj_start[p];
                if (compact) {
                    const Index last = first + C.touching_count[p];
                    for (Index k = first; k < last; ++k) add(C.touching_adj[k]);
                } else {
                    // All pairs, and the list of the touching ones for the next steps.
                    Index kept = first;
                    for (Index k = first; k < C.adj_start[p + 1]; ++k) {
                        const Index e = C.adj[k];
                        add(e);
                        C.touching_adj[kept] = e;
                        kept += C.touching[e >> 1];
                    }
                    C.touching_count[p] = kept - first;
                }
                P.force[p] = f;
                P.torque[p] = t;
                Vec3& v = P.vel[p];
                Vec3& w = P.angvel[p];
                // Cundall's local non-viscous damping on the fluctuating motion: each component of
                // the force is reduced when it accelerates the particle and raised when it brakes
                // it.
                Vec3 fd = f, td = t;
                for (int a = 0; a < 3; ++a) {
                    fd[a] -= damp * std::abs(f[a]) * static_cast<double>((v[a] > 0) - (v[a] < 0));
                    td[a] -= damp * std::abs(t[a]) * static_cast<double>((w[a] > 0) - (w[a] < 0));
                }
                if (energy_on) acc.kinetic_work -= dt * v.dot(L * v) / P.inv_mass[p];
                // Fluctuating velocity in the deforming cell: dv/dt = F/m - L v.
                v += dt * (P.inv_mass[p] * fd - L * v);
                w += dt * P.inv_inertia[p] * td;
                // Work of the damping force over the step: the position advances with the new
                // velocity, so that is the displacement the force acts along.
                if (energy_on) acc.damping += dt * ((f - fd).dot(v) + (t - td).dot(w));
                P.pos[p] = affine * P.pos[p] + dt * v;
                P.drift[p] += dt * v;
                acc.max_drift2 = std::max(acc.max_drift2, P.drift[p].squaredNorm());
            }
            blocks[b] = acc;
        });

    double max_drift2 = 0;
    for (const auto& b : blocks) {
        max_drift2 = std::max(max_drift2, b.max_drift2);
        energy.damping += b.damping;
        energy.boundary_work += b.kinetic_work;
    }
    if (energy_on) energy.boundary_work -= dt * (sums_.stress_sum.cwiseProduct(L)).sum();
    C.touching_list_valid = true;
    max_drift_ = std::sqrt(max_drift2);
    cell.h = affine * cell.h;
    time += dt;
    ++step_count;
}

} // namespace vsl
