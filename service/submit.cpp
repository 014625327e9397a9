#include "service/submit.hpp"

#include "db/clock.hpp"

namespace vsl::service {

namespace {

bool row_exists(db::Store& store, const char* sql, std::int64_t id) {
    auto st = store.connection().cached(sql);
    st->bind(1, id);
    const bool found = st->step();
    st->reset();
    return found;
}

} // namespace

Submission check_submission(db::Store& store, const nlohmann::json& spec,
                            std::vector<jobs::Problem>& problems) {
    Submission s;
    if (!spec.is_object()) {
        problems.push_back({"", "the job spec must be a JSON object"});
        return s;
    }
    s.spec = jobs::parse_spec(spec, problems);
    if (s.spec.test && s.spec.test->sample.source == jobs::SampleSource::id &&
        !row_exists(store, "SELECT 1 FROM samples WHERE id = ?1", s.spec.test->sample.id)) {
        problems.push_back(
            {"sample.id", "no sample with id " + std::to_string(s.spec.test->sample.id) +
                              " in this database (GET /api/samples/{id} lists what a job made)"});
    }
    if (auto it = spec.find("campaign_id"); it != spec.end()) {
        if (!it->is_number_integer()) {
            problems.push_back({"campaign_id", "must be an integer campaign id"});
        } else if (!row_exists(store, "SELECT 1 FROM campaigns WHERE id = ?1",
                               it->get<std::int64_t>())) {
            problems.push_back({"campaign_id", "no campaign with id " + it->dump()});
        } else {
            s.campaign_id = it->get<std::int64_t>();
        }
    }
    if (problems.empty()) s.canonical = jobs::canonical_spec(s.spec);
    return s;
}

std::int64_t queue_job(db::Store& store, const Submission& s, std::int64_t priority) {
    db::NewJob job;
    job.kind = s.spec.kind;
    job.spec_json = s.canonical.dump();
    job.priority = priority;
    job.campaign_id = s.campaign_id;
    job.executor = s.executor;
    return store.insert_job(job);
}

bool claim_job(db::Store& store, std::int64_t id, const std::string& worker) {
    auto st = store.connection().cached(
        "UPDATE jobs SET state = 'running', worker = ?2, started_ms = ?3, updated_ms = ?3, "
        "attempts = attempts + 1 WHERE id = ?1 AND state = 'queued' AND cancel_requested = 0");
    st->bind_all(id, worker, db::unix_now_ms()).run();
    return store.connection().changes() > 0;
}

} // namespace vsl::service
