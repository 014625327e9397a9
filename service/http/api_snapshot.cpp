// A job's sample in 3D: GET /api/jobs/{id}/snapshot (its latest state), as JSON for the page's
// three.js view, or as a VTK .vtu file (particles or contacts) for ParaView and OVITO; its
// stored snapshots along the test (/snapshots, /snapshots/{index}, the slider's views, with each
// sphere's displacement since the first) and the rose of contact normals of one (/fabric).
#include "service/http/api_handlers.hpp"

#include "analysis/fabric.hpp"
#include "analysis/vtk.hpp"
#include "service/queue/snapshots.hpp"

namespace vsl::service {

using namespace api_detail;
using nlohmann::json;

namespace {

json snapshot_json(std::int64_t id, const JobSnapshot& js) {
    const jobs::SampleSnapshot& s = js.snapshot;
    json cell = json::array();
    for (int a = 0; a < 3; ++a)
        for (int b = 0; b < 3; ++b) cell.push_back(s.h(a, b));
    // flat arrays: a 10 000-sphere sample stays a few MB, and the page builds typed arrays
    std::vector<double> pos, branch;
    pos.reserve(3 * s.position.size());
    for (const Vec3& x : s.position) pos.insert(pos.end(), {x[0], x[1], x[2]});
    std::vector<double> stress_kPa, fn, spin;
    for (double p : s.mean_stress_Pa) stress_kPa.push_back(p / 1e3);
    for (const Vec3& w : s.angvel) spin.push_back(w.norm());
    std::vector<Index> ci, cj;
    for (const auto& c : s.contacts) {
        ci.push_back(c.i);
        cj.push_back(c.j);
        branch.insert(branch.end(), {c.branch[0], c.branch[1], c.branch[2]});
        fn.push_back(c.normal_force);
    }
    return {{"job_id", id},
            {"source", js.source},
            {"time_s", s.time},
            {"cell", cell},
            {"spheres", s.position.size()},
            {"position", pos},
            {"radius", s.radius},
            {"coordination", s.coordination},
            {"mean_stress_kPa", stress_kPa},
            {"spin_rad_s", spin},
            {"contacts",
             {{"count", s.contacts.size()},
              {"i", ci},
              {"j", cj},
              {"branch", branch},
              {"normal_force_N", fn}}}};
}

json entry_json(std::size_t index, const SnapshotEntry& e) {
    json j = {{"index", index}, {"source", e.source}};
    if (e.stored) {
        j.update({{"record", e.stored->record},
                  {"axial_strain", e.stored->axial_strain},
                  {"time_s", e.stored->time_s},
                  {"end", e.stored->end},
                  {"bytes", e.stored->bytes}});
    } else {
        j.update({{"record", nullptr}, {"axial_strain", nullptr}, {"time_s", nullptr}});
    }
    return j;
}

/// The ?format= and ?part= of a snapshot route: "json", or the part of a .vtu.
struct SnapshotFormat {
    bool vtu = false;
    std::string part;
};

SnapshotFormat snapshot_format(const Request& r) {
    const std::string format = r.query_value("format").value_or("json");
    if (format != "json" && format != "vtu")
        throw ApiError::bad_field("format",
                                  "'" + format.substr(0, 40) + "' is not one of json, vtu");
    const std::string part = r.query_value("part").value_or("particles");
    if (part != "particles" && part != "contacts")
        throw ApiError::bad_field("part",
                                  "'" + part.substr(0, 40) + "' is not one of particles, contacts");
    return {format == "vtu", part};
}

ApiError unreadable(std::int64_t id, const std::exception& e) {
    return ApiError(422, "unreadable_state",
                    "job " + std::to_string(id) +
                        ": its stored state cannot be read by this build: " + e.what());
}

Response vtu_response(const std::string& name, const std::string& text) {
    Response res = text_response(200, "application/xml", text);
    res.headers["Content-Disposition"] = "attachment; filename=\"" + name + ".vtu\"";
    return res;
}

/// The job's views, or the 404 that says why it has none.
std::vector<SnapshotEntry> entries_of(db::Store& store, const db::JobRow& job) {
    std::string why;
    std::vector<SnapshotEntry> entries;
    try {
        entries = job_snapshots(store, job, why);
    } catch (const std::exception& e) {
        throw unreadable(job.id, e);
    }
    if (entries.empty()) throw ApiError::not_found(why);
    return entries;
}

SnapshotView view_at(db::Store& store, const db::JobRow& job, std::int64_t index) {
    const auto entries = entries_of(store, job);
    if (index < 0 || index >= std::int64_t(entries.size()))
        throw ApiError::not_found("job " + std::to_string(job.id) + " has " +
                                  std::to_string(entries.size()) + " snapshots (indices 0 to " +
                                  std::to_string(entries.size() - 1) + "), not " +
                                  std::to_string(index));
    try {
        return snapshot_view(store, job, entries, std::size_t(index));
    } catch (const std::out_of_range& e) {
        throw ApiError::not_found(e.what());
    } catch (const std::exception& e) {
        throw unreadable(job.id, e);
    }
}

int axis_of(char c) {
    return c == 'x' ? 0 : c == 'y' ? 1 : c == 'z' ? 2 : -1;
}

} // namespace

Response Api::Handlers::job_snapshot(const Request& r) const {
    const std::int64_t id = path_id(r);
    const SnapshotFormat f = snapshot_format(r);
    auto store = stores.acquire();
    const db::JobRow job = require_job(*store, id);
    std::string why;
    std::optional<JobSnapshot> snap;
    try {
        snap = vsl::service::job_snapshot(*store, job, why);
    } catch (const std::exception& e) {
        throw unreadable(id, e);
    }
    if (!snap) throw ApiError::not_found(why);
    if (!f.vtu) return json_response(200, snapshot_json(id, *snap));
    return vtu_response("job-" + std::to_string(id) + "-" + f.part,
                        f.part == "particles" ? analysis::particles_vtu(snap->snapshot)
                                              : analysis::contacts_vtu(snap->snapshot));
}

Response Api::Handlers::job_snapshots(const Request& r) const {
    const std::int64_t id = path_id(r);
    auto store = stores.acquire();
    const db::JobRow job = require_job(*store, id);
    const auto entries = entries_of(*store, job);
    json list = json::array();
    for (std::size_t k = 0; k < entries.size(); ++k) list.push_back(entry_json(k, entries[k]));
    return json_response(200, {{"job_id", id}, {"count", entries.size()}, {"snapshots", list}});
}

Response Api::Handlers::job_snapshot_at(const Request& r) const {
    const std::int64_t id = path_id(r), index = path_id(r, "index");
    const SnapshotFormat f = snapshot_format(r);
    auto store = stores.acquire();
    const db::JobRow job = require_job(*store, id);
    const SnapshotView v = view_at(*store, job, index);
    const std::string name = "job-" + std::to_string(id) + "-" + std::to_string(index);
    if (f.vtu)
        return vtu_response(name + "-" + f.part,
                            f.part == "particles"
                                ? analysis::particles_vtu(v.snap.snapshot, &v.displacement)
                                : analysis::contacts_vtu(v.snap.snapshot));
    json out = snapshot_json(id, v.snap);
    std::vector<double> flat;
    flat.reserve(3 * v.displacement.size());
    for (const Vec3& d : v.displacement) flat.insert(flat.end(), {d[0], d[1], d[2]});
    out["index"] = index;
    out["displacement_m"] = flat;
    return json_response(200, out);
}

Response Api::Handlers::job_fabric(const Request& r) const {
    const std::int64_t id = path_id(r), index = path_id(r, "index");
    const std::string plane = r.query_value("plane").value_or("xy");
    const int a = plane.size() == 2 ? axis_of(plane[0]) : -1;
    const int b = plane.size() == 2 ? axis_of(plane[1]) : -1;
    if (a < 0 || b < 0 || a == b)
        throw ApiError::bad_field("plane",
                                  "'" + plane.substr(0, 40) +
                                      "' is not two distinct axes of x, y, z (xy, xz, yz)");
    const int bins = static_cast<int>(int_param(r, "bins", 18, 2, 180));
    auto store = stores.acquire();
    const db::JobRow job = require_job(*store, id);
    const SnapshotView v = view_at(*store, job, index);
    const analysis::ContactRose rose = analysis::contact_rose(v.snap.snapshot, a, b, bins);
    json fabric = json::array();
    for (int i = 0; i < 3; ++i)
        for (int j = 0; j < 3; ++j) fabric.push_back(rose.fabric(i, j));
    return json_response(200, {{"job_id", id},
                               {"index", index},
                               {"plane", plane},
                               {"bins", bins},
                               {"bin_deg", 180.0 / bins},
                               {"contacts", rose.contacts},
                               {"count_fraction", rose.count_fraction},
                               {"force_fraction", rose.force_fraction},
                               {"fabric", fabric},
                               {"anisotropy", rose.anisotropy}});
}

} // namespace vsl::service
