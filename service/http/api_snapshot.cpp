// A job's sample in 3D: GET /api/jobs/{id}/snapshot, as JSON for the page's three.js view, or
// as a VTK .vtu file (particles or contacts) for ParaView and OVITO.
#include "service/http/api_handlers.hpp"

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
    std::vector<double> stress_kPa, fn;
    for (double p : s.mean_stress_Pa) stress_kPa.push_back(p / 1e3);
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
            {"contacts",
             {{"count", s.contacts.size()},
              {"i", ci},
              {"j", cj},
              {"branch", branch},
              {"normal_force_N", fn}}}};
}

} // namespace

Response Api::Handlers::job_snapshot(const Request& r) const {
    const std::int64_t id = path_id(r);
    const std::string format = r.query_value("format").value_or("json");
    if (format != "json" && format != "vtu")
        throw ApiError::bad_field("format",
                                  "'" + format.substr(0, 40) + "' is not one of json, vtu");
    const std::string part = r.query_value("part").value_or("particles");
    if (part != "particles" && part != "contacts")
        throw ApiError::bad_field("part",
                                  "'" + part.substr(0, 40) + "' is not one of particles, contacts");
    auto store = stores.acquire();
    const db::JobRow job = require_job(*store, id);
    std::string why;
    std::optional<JobSnapshot> snap;
    try {
        snap = vsl::service::job_snapshot(*store, job, why);
    } catch (const std::exception& e) {
        throw ApiError(422, "unreadable_state",
                       "job " + std::to_string(id) +
                           ": its stored state cannot be read by this "
                           "build: " +
                           e.what());
    }
    if (!snap) throw ApiError::not_found(why);
    if (format == "json") return json_response(200, snapshot_json(id, *snap));
    Response res = text_response(200, "application/xml",
                                 part == "particles" ? analysis::particles_vtu(snap->snapshot)
                                                     : analysis::contacts_vtu(snap->snapshot));
    res.headers["Content-Disposition"] =
        "attachment; filename=\"job-" + std::to_string(id) + "-" + part + ".vtu\"";
    return res;
}

} // namespace vsl::service
