// The scene's time step: dt_safety times the critical step of the contact network it runs
// (critical_step.hpp). A Lanczos estimate of the network is made at the start, when the law or
// the masses change, and at a neighbour rebuild or the end of a step once contacts have formed or
// opened enough to matter (estimate_is_stale); between estimates, each contact that forms adds its
// own bound to its spheres' guard in the step it forms (Weyl's inequality), so the step only falls
// until the next estimate. Every sphere also counts one first contact with an equal sphere (the
// floor), so that a loose cloud takes the step of its first collisions before they happen.
#include "engine/scene.hpp"

#include <algorithm>
#include <cmath>

namespace vsl {

namespace {
/// A new estimate once the guard or the count of touching contacts has moved by this fraction:
/// more often costs Lanczos passes, less often keeps a lower step.
constexpr double estimate_drift = 0.05;
/// ... but not sooner than this many steps per Lanczos iteration of the last estimate (one
/// iteration costs about two steps). Measured on the drained test of a 1000-sphere packing at
/// 30 /s to 10 %: 40 took 91 850 steps (7.1 s), 10 took 76 100 (5.5 s), 4 took 70 550 (5.6 s):
/// between estimates the guard lowers the step as contacts form, and shearing forms many.
constexpr std::int64_t steps_per_iteration = 10;
/// The largest relative rise of the step from one step to the next.
constexpr double dt_rise = 0.01;
} // namespace

double Scene::linear_critical_time_step() const {
    return 2.0 / std::sqrt(step_estimate_.omega2());
}

bool Scene::estimate_is_stale() const {
    const StepEstimate& e = step_estimate_;
    if (e.added.size() != particles.size()) return true;
    if (e.network == 0) return e.added_max > 0; // the first contacts of a cloud
    if (step_count - e.step < steps_per_iteration * e.iterations) return false;
    if (e.added_max > estimate_drift * e.network) return true;
    std::uint64_t touching = 0;
    for (const auto t : contacts.touching) touching += t;
    const double changed =
        std::abs(static_cast<double>(touching) - static_cast<double>(e.touching));
    return changed > estimate_drift * static_cast<double>(e.touching);
}

double Scene::target_dt() const {
    return integrator_.fixed_dt > 0 ? integrator_.fixed_dt
                                    : integrator_.dt_safety * critical_time_step();
}

void Scene::set_dt_from_estimate() {
    guard_grew_ = false;
    const double target = target_dt();
    // A step that falls does so at once (stability); one that rises, after a new estimate,
    // by at most dt_rise a step: the servos and the stress-rate paths act per step, and a jump
    // of the step was a jump of their increments (b of a stress-proportional path off by 1.5 %
    // instead of 0.7 %).
    const bool ramp = integrator_.fixed_dt <= 0 && dt_ > 0 && target > dt_;
    dt_ = ramp ? std::min(target, dt_ * (1 + dt_rise)) : target;
}

void Scene::mark_estimated_springs() {
    ContactList& c = contacts;
    c.estimated = c.touching;
    if (dt_ <= 0) return;
    // The pairs apart that their present speed closes before about the next estimate count as
    // touching: when they form, the guard has nothing to add. An approaching pair within twice
    // the fewest steps to the next estimate at twice its speed; a separating one within those
    // steps at its speed: most contacts that formed between estimates had been separating at
    // the estimate, contacts that chatter a few 1e-4 R apart. The separating ones' shorter
    // horizon keeps out the near-contacts of stiff or low-stress samples, many and mostly never
    // closing (docs/time_step.md). Those that close unforeseen go to the guard as before.
    const double to_next =
        static_cast<double>(steps_per_iteration * std::max(step_estimate_.iterations, 1)) * dt_;
    const Particles& P = particles;
    const auto shifts = cell.shift_vectors();
    for (std::size_t k = 0; k < c.size(); ++k) {
        if (c.touching[k]) continue;
        const Index i = c.i[k], j = c.j[k];
        const Vec3 d = P.pos[j] - P.pos[i] + shifts[c.shift[k]];
        const double dist = d.norm();
        const double gap = dist - P.radius[i] - P.radius[j];
        // fluctuating velocities plus the cell's affine field over the branch
        const double approach = -(P.vel[j] - P.vel[i] + cell.vel_grad * d).dot(d) / dist;
        if (gap < (approach > 0 ? 4 * approach : -approach) * to_next) c.estimated[k] = 1;
    }
}

void Scene::refresh_time_step() {
    const Particles& P = particles;
    StepEstimate& e = step_estimate_;
    e.floor = 0;
    for (std::size_t p = 0; p < P.size(); ++p)
        e.floor = std::max(
            e.floor, lone_contact_omega2(contact_, P.radius[p], P.inv_mass[p], P.inv_inertia[p]));
    // Warm: from the last estimate's Ritz vector (critical_step.hpp).
    std::vector<double> ritz;
    mark_estimated_springs();
    const LanczosStart start{e.ritz.empty() ? nullptr : &e.ritz, &ritz, &contacts.estimated};
    const NetworkOmega2 net = network_omega2(P, contacts, cell, contact_, start);
    e.ritz = std::move(ritz);
    e.network = net.value;
    e.iterations = net.iterations;
    e.touching = 0;
    for (const auto t : contacts.touching) e.touching += t;
    e.added.assign(P.size(), 0.0);
    e.added_max = 0;
    e.step = step_count;
    set_dt_from_estimate();
}

void Scene::refresh_time_step_at_rebuild() {
    if (estimate_is_stale())
        refresh_time_step();
    else
        set_dt_from_estimate();
}

void Scene::guard_formed_contacts() {
    StepEstimate& e = step_estimate_;
    if (e.added.size() != particles.size()) return;
    // Most steps form no contact: then nothing to do, not even the shift vectors.
    if (std::none_of(contact_blocks_.begin(), contact_blocks_.end(),
                     [](const ContactBlockSums& b) { return b.formed > 0; }))
        return;
    const Particles& P = particles;
    const auto shifts = cell.shift_vectors();
    for (const ContactBlockSums& b : contact_blocks_) {
        for (std::size_t k = 0; k < b.formed; ++k) {
            const Index c = formed_[b.begin + k];
            if (contacts.estimated[c]) continue; // its springs are in the estimate already
            contacts.estimated[c] = 1;
            const Index i = contacts.i[c], j = contacts.j[c];
            const double ri = P.radius[i], rj = P.radius[j];
            const double dist = (P.pos[j] - P.pos[i] + shifts[contacts.shift[c]]).norm();
            const double half = 0.5 * (ri + rj - dist);
            const double w2 = contact_omega2(contact_, ri, rj, ri - half, rj - half, P.inv_mass[i],
                                             P.inv_mass[j], P.inv_inertia[i], P.inv_inertia[j]);
            e.added[i] += w2;
            e.added[j] += w2;
            e.added_max = std::max({e.added_max, e.added[i], e.added[j]});
            guard_grew_ = true;
        }
    }
}

} // namespace vsl
