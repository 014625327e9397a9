#include "engine/scene.hpp"

#include "engine/contact_kernel.hpp"

#include <algorithm>
#include <cmath>
#include <cstdlib>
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
constexpr auto avx512_kernels = make_table<8>(std::make_integer_sequence<int, 16>{});
#endif

/// The widest kernel the CPU runs, or no wider than VSL_SIMD asks: "base" (the build's own),
/// "avx2" or "avx512". All give the same bits; the switch is there to show it.
const std::array<KernelFn, 16>& kernels_for_cpu() {
#ifdef VSL_HAVE_AVX2_KERNEL
    const char* simd = std::getenv("VSL_SIMD");
    const std::string cap = simd ? simd : "";
    if (cap != "base" && cap != "avx2" && __builtin_cpu_supports("avx512f") &&
        __builtin_cpu_supports("avx512dq"))
        return avx512_kernels;
    if (cap != "base" && __builtin_cpu_supports("avx2")) return avx2_kernels;
#endif
    return base_kernels;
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
    kernel_ = kernels_for_cpu()[bits];
}

void Scene::set_contact_params(const ContactParams& p) {
    const bool had_rolling = contact_.rolling();
    contact_ = p;
    check_inputs();
    select_kernel();
    if (contact_.rolling() && !had_rolling) contacts.clear_rolling_history();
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

    for_blocks(
        P.size(), integrator_.threads, [&](std::size_t b, std::size_t begin, std::size_t end) {
            // The loop works on plain doubles through local pointers: with Eigen's Vec3 it kept
            // its temporaries on the stack and reloaded every array pointer after each store.
            // The sums keep Eigen's order: dot products and norms left to right, a matrix times
            // a vector (x0 + x1) + x2 in rows 0 and 1 and x0 + (x1 + x2) in row 2 (one SSE2
            // packet for the first two rows, a scalar reduction for the last).
            const double l[3][3] = {{L(0, 0), L(0, 1), L(0, 2)},
                                    {L(1, 0), L(1, 1), L(1, 2)},
                                    {L(2, 0), L(2, 1), L(2, 2)}};
            const double m[3][3] = {{affine(0, 0), affine(0, 1), affine(0, 2)},
                                    {affine(1, 0), affine(1, 1), affine(1, 2)},
                                    {affine(2, 0), affine(2, 1), affine(2, 2)}};
            auto times = [](const double(&a)[3][3], const double* x, double* y) {
                y[0] = (a[0][0] * x[0] + a[0][1] * x[1]) + a[0][2] * x[2];
                y[1] = (a[1][0] * x[0] + a[1][1] * x[1]) + a[1][2] * x[2];
                y[2] = a[2][0] * x[0] + (a[2][1] * x[1] + a[2][2] * x[2]);
            };
            auto dot3 = [](const double* x, const double* y) {
                return x[0] * y[0] + x[1] * y[1] + x[2] * y[2];
            };
            const double h = dt, cd = damp;
            const bool energy = energy_on, full_list = !compact;
            const double* const out = C.outputs.data();
            const Index* const slot_of = C.slot_of.data();
            const Index* const adj_start = C.adj_start.data();
            const Index* const adj = C.adj.data();
            const std::uint8_t* const touching = C.touching.data();
            Index* const touching_adj = C.touching_adj.data();
            Index* const touching_count = C.touching_count.data();
            double* const pos = P.pos.data()->data();
            double* const vel = P.vel.data()->data();
            double* const angvel = P.angvel.data()->data();
            double* const force_p = P.force.data()->data();
            double* const torque_p = P.torque.data()->data();
            double* const drift = P.drift.data()->data();
            const double* const inv_mass = P.inv_mass.data();
            const double* const inv_inertia = P.inv_inertia.data();

            ParticleBlockSums acc;
            for (std::size_t p = begin; p < end; ++p) {
                // Gather in a fixed order: bit-identical sums whatever the thread count.
                double f[3] = {0, 0, 0}, t[3] = {0, 0, 0};
                // Adjacency entry e: pair e >> 1, this particle its j side when e & 1. The sides
                // come in no predictable order, so the side picks by index, not by a branch:
                // f - x is f + (-1 x) exactly in IEEE arithmetic, signed zeros included.
                auto add = [&](Index e) {
                    const Index side = e & 1;
                    const double sign = side_sign[side];
                    const double* fc =
                        out + output_at(static_cast<std::size_t>(slot_of[e >> 1]), 0);
                    const double* tc = fc + 8 * (3 + 3 * side);
                    for (int a = 0; a < 3; ++a) {
                        f[a] += sign * fc[8 * a];
                        t[a] += tc[8 * a];
                    }
                };
                const Index first = adj_start[p];
                if (!full_list) {
                    const Index last = first + touching_count[p];
                    for (Index k = first; k < last; ++k) add(touching_adj[k]);
                } else {
                    // All pairs, and the list of the touching ones for the next steps.
                    Index kept = first;
                    for (Index k = first; k < adj_start[p + 1]; ++k) {
                        const Index e = adj[k];
                        add(e);
                        touching_adj[kept] = e;
                        kept += touching[e >> 1];
                    }
                    touching_count[p] = kept - first;
                }
                const std::size_t q = 3 * p;
                double v[3], w[3], fd[3], td[3];
                for (int a = 0; a < 3; ++a) {
                    force_p[q + a] = f[a];
                    torque_p[q + a] = t[a];
                    v[a] = vel[q + a];
                    w[a] = angvel[q + a];
                    // Cundall's local non-viscous damping on the fluctuating motion: each
                    // component of the force is reduced when it accelerates the particle and
                    // raised when it brakes it.
                    fd[a] =
                        f[a] - cd * std::abs(f[a]) * static_cast<double>((v[a] > 0) - (v[a] < 0));
                    td[a] =
                        t[a] - cd * std::abs(t[a]) * static_cast<double>((w[a] > 0) - (w[a] < 0));
                }
                double lv[3];
                times(l, v, lv);
                if (energy) acc.kinetic_work -= h * dot3(v, lv) / inv_mass[p];
                // Fluctuating velocity in the deforming cell: dv/dt = F/m - L v.
                const double im = inv_mass[p], hii = h * inv_inertia[p];
                for (int a = 0; a < 3; ++a) {
                    v[a] += h * (im * fd[a] - lv[a]);
                    w[a] += hii * td[a];
                }
                // Work of the damping force over the step: the position advances with the new
                // velocity, so that is the displacement the force acts along.
                if (energy) {
                    const double df[3] = {f[0] - fd[0], f[1] - fd[1], f[2] - fd[2]};
                    const double dm[3] = {t[0] - td[0], t[1] - td[1], t[2] - td[2]};
                    acc.damping += h * (dot3(df, v) + dot3(dm, w));
                }
                double mx[3];
                times(m, pos + q, mx);
                for (int a = 0; a < 3; ++a) {
                    vel[q + a] = v[a];
                    angvel[q + a] = w[a];
                    pos[q + a] = mx[a] + h * v[a];
                    drift[q + a] += h * v[a];
                }
                acc.max_drift2 = std::max(acc.max_drift2, dot3(drift + q, drift + q));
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
