#include "jobs/snapshot.hpp"

#include "engine/byte_stream.hpp"
#include "engine/checkpoint.hpp"
#include "jobs/job_state.hpp"

#include <cmath>
#include <cstdint>
#include <stdexcept>

namespace vsl::jobs {

namespace {

constexpr std::uint64_t snapshot_magic = 0x3130'504e'534c'5356ull; // "VSLSNP01"

/// Adds a touching contact (its branch and force on j set) with what it gives its two spheres:
/// one contact each, and its share of their mean stress. False (nothing added) for a contact
/// of coincident centres, which has no normal.
bool add_contact(SampleSnapshot& out, SnapshotContact ct) {
    const double d = ct.branch.norm();
    if (!(d > 0)) return false;
    // compression-positive: a compressed contact pushes j away from i, along the branch
    ct.normal_force = ct.force.dot(ct.branch / d);
    out.coordination[ct.i] += 1;
    out.coordination[ct.j] += 1;
    // Love-Weber on one sphere, sigma_k = -(1/V_k) sum f (x) (x_c - x_k), compression-
    // positive; its trace over 3 is f_n r_k / (3 V_k) for either sphere of the contact.
    for (Index m : {ct.i, ct.j}) {
        const double r = out.radius[m];
        const double v = 4.0 / 3.0 * pi * r * r * r;
        out.mean_stress_Pa[m] += ct.normal_force * r / (3 * v);
    }
    out.contacts.push_back(ct);
    return true;
}

void start_spheres(SampleSnapshot& out) {
    out.coordination.assign(out.radius.size(), 0);
    out.mean_stress_Pa.assign(out.radius.size(), 0.0);
}

} // namespace

SampleSnapshot snapshot_of(const Scene& s) {
    SampleSnapshot out;
    const Particles& p = s.particles;
    const ContactList& c = s.contacts;
    out.h = s.cell.h;
    out.time = s.time;
    out.position = p.pos;
    out.radius = p.radius;
    out.angvel = p.angvel;
    start_spheres(out);
    const auto shifts = s.cell.shift_vectors();
    for (std::size_t k = 0; k < c.size(); ++k) {
        if (!c.touching[k]) continue;
        SnapshotContact ct;
        ct.i = c.i[k];
        ct.j = c.j[k];
        ct.branch = p.pos[ct.j] + shifts[c.shift[k]] - p.pos[ct.i];
        // force_of is the force on i; j gets the opposite
        ct.force = -c.force_of(k);
        add_contact(out, ct);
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

int snapshots_within_budget(int asked, std::size_t spheres) {
    const std::size_t one = std::max<std::size_t>(1, spheres) * snapshot_bytes_per_sphere;
    const std::size_t fit = snapshot_budget_bytes / one;
    return static_cast<int>(std::min<std::size_t>(asked, fit > 2 ? fit - 2 : 0));
}

std::string encode_snapshot(const SampleSnapshot& s) {
    ByteWriter w;
    w.put(snapshot_magic);
    w.put(s.h);
    w.put(s.time);
    w.put_vector(s.position);
    w.put_vector(s.radius);
    w.put_vector(s.angvel);
    std::vector<Index> i, j;
    std::vector<Vec3> branch, force;
    for (const SnapshotContact& c : s.contacts) {
        i.push_back(c.i);
        j.push_back(c.j);
        branch.push_back(c.branch);
        force.push_back(c.force);
    }
    for (const auto* v : {&i, &j}) w.put_vector(*v);
    for (const auto* v : {&branch, &force}) w.put_vector(*v);
    return w.take();
}

SampleSnapshot decode_snapshot(const std::string& bytes) {
    ByteReader r(bytes);
    if (r.get<std::uint64_t>() != snapshot_magic) throw std::runtime_error("not a vsl snapshot");
    SampleSnapshot out;
    out.h = r.get<Mat3>();
    out.time = r.get<double>();
    out.position = r.get_vector<Vec3>();
    out.radius = r.get_vector<double>();
    out.angvel = r.get_vector<Vec3>();
    const auto i = r.get_vector<Index>(), j = r.get_vector<Index>();
    const auto branch = r.get_vector<Vec3>(), force = r.get_vector<Vec3>();
    const std::size_t n = out.radius.size();
    if (out.position.size() != n || out.angvel.size() != n || j.size() != i.size() ||
        branch.size() != i.size() || force.size() != i.size() || !r.at_end())
        throw std::runtime_error("a snapshot of inconsistent sizes");
    start_spheres(out);
    for (std::size_t k = 0; k < i.size(); ++k) {
        if (i[k] < 0 || j[k] < 0 || std::size_t(i[k]) >= n || std::size_t(j[k]) >= n)
            throw std::runtime_error("a snapshot's contact names a sphere it does not hold");
        add_contact(out, {i[k], j[k], branch[k], force[k], 0});
    }
    return out;
}

std::vector<Vec3> displacement_since(const SampleSnapshot& first, const SampleSnapshot& now) {
    const std::size_t n = now.position.size();
    if (first.position.size() != n) return {};
    const Mat3 inv_first = first.h.inverse(), inv_now = now.h.inverse();
    std::vector<Vec3> out(n);
    for (std::size_t k = 0; k < n; ++k) {
        const Vec3 s0 = inv_first * first.position[k];
        Vec3 ds = inv_now * now.position[k] - s0;
        for (int a = 0; a < 3; ++a) ds[a] -= std::round(ds[a]);
        out[k] = now.h * (s0 + ds) - first.position[k];
    }
    return out;
}

} // namespace vsl::jobs
