#include "engine/checkpoint.hpp"

#include "engine/byte_stream.hpp"

#include <algorithm>
#include <array>
#include <cstddef>
#include <cstring>

namespace vsl {

namespace {
constexpr std::uint64_t magic_v1 = 0x31544b43'4c5356ULL; // "VSLCKT1"
// Version 2 adds the time step's estimate (critical_step.hpp), so that a resumed run takes the
// same steps; version 3 its Ritz vector, the next estimate's start.
constexpr std::uint64_t magic_v2 = 0x32544b43'4c5356ULL; // "VSLCKT2"
// Version 4 adds the energy ledger's last step (the trapezoidal boundary work); version 5 the
// contacts' bond states (ContactParams::adhesion_lost_at_slip, in a byte that was padding).
constexpr std::uint64_t magic_v3 = 0x33544b43'4c5356ULL; // "VSLCKT3"
constexpr std::uint64_t magic_v4 = 0x34544b43'4c5356ULL; // "VSLCKT4"
// Version 6 adds IntegratorParams::rotational_inertia_scale (at the struct's end) and the pairs'
// ContactList::estimated.
constexpr std::uint64_t magic_v5 = 0x35544b43'4c5356ULL; // "VSLCKT5"
// Version 7 adds the controller's shear components and per-axis gains (after the version 6
// controller's bytes) and the scene's shear moduli.
constexpr std::uint64_t magic_v6 = 0x36544b43'4c5356ULL; // "VSLCKT6"
constexpr std::uint64_t magic = 0x37544b43'4c5356ULL;    // "VSLCKT7"

// Versions 1 to 4 stored ContactParams with the byte after use_constant_mu as padding: the
// struct's size and the other fields' places are unchanged, and that byte is read as false.
static_assert(sizeof(ContactParams) == 80 && offsetof(ContactParams, use_constant_mu) == 64 &&
                  offsetof(ContactParams, adhesion_lost_at_slip) == 65 &&
                  offsetof(ContactParams, constant_mu) == 72,
              "ContactParams' layout is part of the checkpoint format");

/// IntegratorParams as versions 1 to 5 stored it (moments of inertia unscaled).
struct IntegratorV5 {
    double density, damping, density_scale, dt_safety, fixed_dt, skin_factor;
    int threads;
};
static_assert(offsetof(IntegratorParams, threads) == offsetof(IntegratorV5, threads) &&
                  offsetof(IntegratorParams, skin_factor) == offsetof(IntegratorV5, skin_factor),
              "IntegratorParams' layout is part of the checkpoint format");

/// The diagonal controller as versions 1 to 6 stored it (CellController's fields up to
/// stiffness_every); version 7 puts the rest after it (put_controller_tail).
struct ControllerV6 {
    bool enabled = false;
    std::array<AxisControl, 3> axes{};
    double max_strain_rate = 0, gain = 0, integral_gain = 0;
    int stiffness_every = 0;
};

// The controller holds Eigen vectors, so the compiler will not clear its padding
// (__builtin_clear_padding takes trivially copyable types only): its bytes are put together
// field by field over zeros. A field added to AxisControl changes these sizes.
static_assert(sizeof(AxisControl) == 96 && sizeof(ControllerV6) == 328,
              "ControllerV6's fields are listed in controller_bytes");

ControllerV6 controller_v6(const CellController& c) {
    return {c.enabled, c.axes, c.max_strain_rate, c.gain, c.integral_gain, c.stiffness_every};
}

/// The version 6 fields into c (the others keep their defaults, or the version 7 tail's).
void set_controller_v6(CellController& c, const ControllerV6& v) {
    c.enabled = v.enabled;
    c.axes = v.axes;
    c.max_strain_rate = v.max_strain_rate;
    c.gain = v.gain;
    c.integral_gain = v.integral_gain;
    c.stiffness_every = v.stiffness_every;
}

std::array<unsigned char, sizeof(ControllerV6)> controller_bytes(const ControllerV6& c) {
    std::array<unsigned char, sizeof(ControllerV6)> b{};
    const auto* base = reinterpret_cast<const unsigned char*>(&c);
    const auto put = [&](const auto& field) {
        std::memcpy(b.data() + (reinterpret_cast<const unsigned char*>(&field) - base),
                    static_cast<const void*>(&field), sizeof field);
    };
    put(c.enabled);
    for (const AxisControl& a : c.axes) {
        put(a.mode);
        put(a.strain_rate);
        put(a.weights);
        put(a.target);
        put(a.target_rate);
        put(a.target_time);
        put(a.follow);
        put(a.integral);
    }
    put(c.max_strain_rate);
    put(c.gain);
    put(c.integral_gain);
    put(c.stiffness_every);
    return b;
}

void put_controller_tail(ByteWriter& w, const CellController& c) {
    w.put(c.axis_gain);
    w.put(c.drive_shear);
    for (const ShearControl& k : c.shear) {
        w.put(k.mode);
        for (double x : {k.strain_rate, k.target, k.target_rate, k.target_time, k.gain,
                         k.integral_gain, k.integral})
            w.put(x);
    }
}

void get_controller_tail(ByteReader& r, CellController& c) {
    c.axis_gain = r.get<Vec3>();
    c.drive_shear = r.get<bool>();
    for (ShearControl& k : c.shear) {
        k.mode = r.get<ShearMode>();
        for (double* x : {&k.strain_rate, &k.target, &k.target_rate, &k.target_time, &k.gain,
                          &k.integral_gain, &k.integral})
            *x = r.get<double>();
    }
}

/// The energy ledger as versions 1 to 3 stored it.
struct LedgerV3 {
    double boundary_work, damping, sliding, rolling, broken, initial_elastic, initial_kinetic;
};
} // namespace

struct SceneAccess {
    static void save(const Scene& s, ByteWriter& w) {
        w.put(magic);
        w.put(s.contact_);
        // Stored with one thread: how many threads a run used is the executor's, never the
        // state's (a job's runner sets its own on load), and the bytes are the same either way.
        IntegratorParams ip = s.integrator_;
        ip.threads = 1;
        w.put(ip);
        w.put(s.track_energy_);
        w.put(s.dt_);
        const StepEstimate& e = s.step_estimate_;
        w.put(e.network);
        w.put(e.floor);
        w.put_vector(e.added);
        w.put(e.touching);
        w.put(e.step);
        w.put(e.iterations);
        w.put_vector(e.ritz);
        w.put(s.guard_grew_);
        w.put(s.skin_);
        w.put(s.r_max_);
        w.put(s.h_at_build_);
        w.put(s.max_drift_);
        w.put(s.sums_);
        w.put(s.stiffness_cache_);
        w.put(s.stiffness_step_);
        w.put(s.cell);
        w.put(controller_bytes(controller_v6(s.controller)));
        put_controller_tail(w, s.controller);
        w.put(s.shear_moduli_cache_);
        w.put(s.energy);
        w.put(s.rng.state());
        w.put(s.time);
        w.put(s.step_count);
        w.put(s.rebuild_count);
        const Particles& p = s.particles;
        for (const auto* v : {&p.pos, &p.vel, &p.angvel, &p.force, &p.torque, &p.drift})
            w.put_vector(*v);
        for (const auto* v : {&p.radius, &p.inv_mass, &p.inv_inertia}) w.put_vector(*v);
        const ContactList& c = s.contacts;
        w.put_vector(c.i);
        w.put_vector(c.j);
        w.put_vector(c.shift);
        w.put_vector(c.touching);
        // Per pair, as before slots: the file does not depend on the kernel's block layout.
        w.put_vector(c.per_pair(&ContactList::ft_of));
        w.put_vector(s.contact_.rolling() ? c.per_pair(&ContactList::mr_of) : std::vector<Vec3>{});
        w.put_vector(c.per_pair(&ContactList::force_of));
        w.put_vector(c.per_pair(&ContactList::torque_i_of));
        w.put_vector(c.per_pair(&ContactList::torque_j_of));
        w.put_vector(c.bond_lost);
        w.put_vector(c.estimated);
    }

    static Scene load(ByteReader& r) {
        const auto version = r.get<std::uint64_t>();
        if (version != magic && version != magic_v6 && version != magic_v5 && version != magic_v4 &&
            version != magic_v3 && version != magic_v2 && version != magic_v1)
            throw std::runtime_error("not a vsl engine checkpoint (bad magic or version)");
        Scene s;
        // Version 7 changed the controller only: what versions 6 and 7 share reads alike.
        const bool v6 = version == magic || version == magic_v6;
        s.contact_ = r.get<ContactParams>();
        if (!v6 && version != magic_v5) s.contact_.adhesion_lost_at_slip = false;
        if (v6) {
            s.integrator_ = r.get<IntegratorParams>();
        } else {
            const auto o = r.get<IntegratorV5>();
            s.integrator_ =
                IntegratorParams{o.density,  o.damping,     o.density_scale, o.dt_safety,
                                 o.fixed_dt, o.skin_factor, o.threads,       1.0};
        }
        s.track_energy_ = r.get<bool>();
        s.dt_ = r.get<double>();
        if (version != magic_v1) {
            StepEstimate& e = s.step_estimate_;
            e.network = r.get<double>();
            e.floor = r.get<double>();
            e.added = r.get_vector<double>();
            e.added_max = e.added.empty() ? 0.0 : *std::max_element(e.added.begin(), e.added.end());
            e.touching = r.get<std::uint64_t>();
            e.step = r.get<std::int64_t>();
            e.iterations = r.get<int>();
            if (v6 || version == magic_v5 || version == magic_v4 || version == magic_v3)
                e.ritz = r.get_vector<double>();
            s.guard_grew_ = r.get<bool>();
        }
        s.skin_ = r.get<double>();
        s.r_max_ = r.get<double>();
        s.h_at_build_ = r.get<Mat3>();
        s.max_drift_ = r.get<double>();
        s.sums_ = r.get<StepSums>();
        s.stiffness_cache_ = r.get<Mat3>();
        s.stiffness_step_ = r.get<std::int64_t>();
        s.cell = r.get<Cell>();
        set_controller_v6(s.controller, r.get<ControllerV6>());
        if (version == magic) {
            get_controller_tail(r, s.controller);
            s.shear_moduli_cache_ = r.get<Vec3>();
        }
        if (v6 || version == magic_v5 || version == magic_v4) {
            s.energy = r.get<EnergyLedger>();
        } else {
            // An older ledger: its next step's work is a left point (work_dt = 0).
            const auto o = r.get<LedgerV3>();
            s.energy.boundary_work = o.boundary_work;
            s.energy.damping = o.damping;
            s.energy.sliding = o.sliding;
            s.energy.rolling = o.rolling;
            s.energy.broken = o.broken;
            s.energy.initial_elastic = o.initial_elastic;
            s.energy.initial_kinetic = o.initial_kinetic;
        }
        s.rng.set_state(r.get<std::array<std::uint64_t, 4>>());
        s.time = r.get<double>();
        s.step_count = r.get<std::int64_t>();
        s.rebuild_count = r.get<std::int64_t>();
        Particles& p = s.particles;
        for (auto* v : {&p.pos, &p.vel, &p.angvel, &p.force, &p.torque, &p.drift})
            *v = r.get_vector<Vec3>();
        for (auto* v : {&p.radius, &p.inv_mass, &p.inv_inertia}) *v = r.get_vector<double>();
        ContactList& c = s.contacts;
        c.i = r.get_vector<Index>();
        c.j = r.get_vector<Index>();
        c.shift = r.get_vector<std::uint8_t>();
        c.touching = r.get_vector<std::uint8_t>();
        const auto ft = r.get_vector<Vec3>(), mr = r.get_vector<Vec3>();
        const auto force = r.get_vector<Vec3>(), torque_i = r.get_vector<Vec3>(),
                   torque_j = r.get_vector<Vec3>();
        if (v6 || version == magic_v5) c.bond_lost = r.get_vector<std::uint8_t>();
        // Older files: every pair counts with the guard when it forms, as they did.
        if (v6)
            c.estimated = r.get_vector<std::uint8_t>();
        else
            c.estimated.assign(c.i.size(), 0);
        if (!r.at_end()) throw std::runtime_error("checkpoint has trailing bytes");
        const std::size_t n = p.radius.size();
        for (auto sz : {p.pos.size(), p.vel.size(), p.angvel.size(), p.inv_mass.size()})
            if (sz != n) throw std::runtime_error("checkpoint particle arrays disagree");
        for (auto sz : {c.j.size(), c.shift.size(), c.touching.size(), c.estimated.size(),
                        ft.size(), force.size(), torque_i.size(), torque_j.size()})
            if (sz != c.i.size()) throw std::runtime_error("checkpoint contact arrays disagree");
        if (!mr.empty() && mr.size() != c.i.size())
            throw std::runtime_error("checkpoint contact arrays disagree");
        if (c.bond_lost.size() != (s.contact_.fragile_bonds() ? c.i.size() : 0))
            throw std::runtime_error("checkpoint bond states disagree with its contact law");
        for (std::size_t k = 0; k < c.i.size(); ++k)
            if (c.i[k] < 0 || c.j[k] < 0 || static_cast<std::size_t>(c.i[k]) >= n ||
                static_cast<std::size_t>(c.j[k]) >= n || c.shift[k] > 26)
                throw std::runtime_error("checkpoint contact index out of range");
        c.set_slots(ft, mr, &force, &torque_i, &torque_j);
        c.build_adjacency(n);
        c.set_pair_constants(p.radius);
        s.select_kernel();
        // A version 1 checkpoint keeps its step until the next rebuild estimates the network.
        if (version == magic_v1) {
            const double dt = s.dt_;
            s.refresh_time_step();
            s.dt_ = dt;
        }
        return s;
    }
};

std::string save_checkpoint(const Scene& s) {
    ByteWriter w;
    SceneAccess::save(s, w);
    return w.take();
}

Scene load_checkpoint(const std::string& bytes) {
    ByteReader r(bytes);
    return SceneAccess::load(r);
}

std::uint64_t state_hash(const Scene& s) {
    std::uint64_t h = 1469598103934665603ULL;
    auto mix = [&](const void* data, std::size_t n) {
        const auto* b = static_cast<const unsigned char*>(data);
        for (std::size_t k = 0; k < n; ++k) h = (h ^ b[k]) * 1099511628211ULL;
    };
    const auto& p = s.particles;
    mix(p.pos.data(), p.pos.size() * sizeof(Vec3));
    mix(p.vel.data(), p.vel.size() * sizeof(Vec3));
    mix(p.angvel.data(), p.angvel.size() * sizeof(Vec3));
    const auto ft = s.contacts.per_pair(&ContactList::ft_of);
    mix(ft.data(), ft.size() * sizeof(Vec3));
    if (s.contact_params().rolling()) {
        const auto mr = s.contacts.per_pair(&ContactList::mr_of);
        mix(mr.data(), mr.size() * sizeof(Vec3));
    }
    mix(s.contacts.bond_lost.data(), s.contacts.bond_lost.size());
    mix(s.contacts.estimated.data(), s.contacts.estimated.size());
    mix(s.cell.h.data(), sizeof(double) * 9);
    mix(&s.time, sizeof(double));
    return h;
}

} // namespace vsl
