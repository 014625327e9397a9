#include "jobs/snapshot.hpp"

#include "engine/checkpoint.hpp"
#include "jobs/job_state.hpp"

#include <stdexcept>

namespace vsl::jobs {

SampleSnapshot snapshot_of(const Scene& s) {
    SampleSnapshot out;
    const Particles& p = s.particles;
    const ContactList& c = s.contacts;
    out.h = s.cell.h;
    out.time = s.time;
    out.position = p.pos;
    out.radius = p.radius;
    out.coordination.assign(p.size(), 0);
    out.mean_stress_Pa.assign(p.size(), 0.0);
    const auto shifts = s.cell.shift_vectors();
    for (std::size_t k = 0; k < c.size(); ++k) {
        if (!c.touching[k]) continue;
        SnapshotContact ct;
        ct.i = c.i[k];
        ct.j = c.j[k];
        ct.branch = p.pos[ct.j] + shifts[c.shift[k]] - p.pos[ct.i];
        const double d = ct.branch.norm();
        if (!(d > 0)) continue;
        const Vec3 n = ct.branch / d;
        // force_of is the force on i; a compressed contact pushes i away from j (along -n).
        const Vec3 on_i = c.force_of(k);
        ct.force = -on_i;
        ct.normal_force = -on_i.dot(n);
        out.coordination[ct.i] += 1;
        out.coordination[ct.j] += 1;
        // Love-Weber on one sphere, sigma_k = -(1/V_k) sum f (x) (x_c - x_k), compression-
        // positive; its trace over 3 is f_n r_k / (3 V_k) for either sphere of the contact.
        for (Index m : {ct.i, ct.j}) {
            const double r = p.radius[m];
            const double v = 4.0 / 3.0 * pi * r * r * r;
            out.mean_stress_Pa[m] += ct.normal_force * r / (3 * v);
        }
        out.contacts.push_back(ct);
    }
    return out;
}

SampleSnapshot snapshot_from_checkpoint(const std::string& bytes) {
    return snapshot_of(load_checkpoint(bytes));
}

Packing packing_of(const SampleSnapshot& s) {
    Packing p;
    p.h = s.h;
    p.positions = s.position;
    p.radii = s.radius;
    return p;
}

SampleSnapshot snapshot_from_job_state(const std::string& bytes) {
    const JobState st = load_job_state(bytes);
    if (!st.scene) throw std::runtime_error("the job's checkpoint holds no sample yet");
    return snapshot_of(*st.scene);
}

} // namespace vsl::jobs
