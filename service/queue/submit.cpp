#include "service/queue/submit.hpp"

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

/// A test on the sample another job makes waits for that job; it must be able to make one.
void check_sample_job(db::Store& store, Submission& s, std::vector<jobs::Problem>& problems) {
    const std::int64_t id = s.spec.test->sample.id;
    const std::string name = "job " + std::to_string(id);
    const auto job = store.get_job(id);
    if (!job) {
        problems.push_back({"sample.job", "no " + name + " in this database"});
    } else if (job->state == db::JobState::failed || job->state == db::JobState::cancelled) {
        problems.push_back({"sample.job", name + " is " + std::string(db::to_string(job->state)) +
                                              ": it will make no sample"});
    } else if (job->state == db::JobState::done && store.samples_of_job(id).empty()) {
        problems.push_back({"sample.job", name + " made no sample"});
    } else {
        s.depends_on = id;
    }
}

} // namespace

Submission parse_submission(const nlohmann::json& spec, std::vector<jobs::Problem>& problems) {
    Submission s;
    if (!spec.is_object()) {
        problems.push_back({"", "the job spec must be a JSON object"});
        return s;
    }
    s.spec = jobs::parse_spec(spec, problems);
    if (problems.empty()) {
        s.canonical = jobs::canonical_spec(s.spec);
        s.canonical_text = s.canonical.dump(); // before the write lock: the insert stores it
    }
    return s;
}

void check_stored(db::Store& store, const nlohmann::json& spec, Submission& s,
                  std::vector<jobs::Problem>& problems) {
    if (!spec.is_object()) return;
    if (s.spec.test && s.spec.test->sample.source == jobs::SampleSource::id &&
        !row_exists(store, "SELECT 1 FROM samples WHERE id = ?1", s.spec.test->sample.id)) {
        problems.push_back(
            {"sample.id", "no sample with id " + std::to_string(s.spec.test->sample.id) +
                              " in this database (GET /api/samples/{id} lists what a job made)"});
    }
    if (s.spec.test && s.spec.test->sample.source == jobs::SampleSource::job)
        check_sample_job(store, s, problems);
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
}

Submission check_submission(db::Store& store, const nlohmann::json& spec,
                            std::vector<jobs::Problem>& problems) {
    Submission s = parse_submission(spec, problems);
    check_stored(store, spec, s, problems);
    return s;
}

std::int64_t queue_job(db::Store& store, const Submission& s, std::int64_t priority) {
    db::NewJob job;
    job.kind = jobs::to_string(s.spec.kind);
    job.spec_json = s.canonical_text.empty() ? s.canonical.dump() : s.canonical_text;
    job.spec_canonical = true; // nlohmann's dump sorts keys: canonical_json's text
    job.priority = priority;
    job.campaign_id = s.campaign_id;
    job.executor = s.executor;
    job.depends_on = s.depends_on;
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
