#include "service/queue/snapshots.hpp"

#include <nlohmann/json.hpp>

namespace vsl::service {

namespace {

std::optional<JobSnapshot> from_sample(db::Store& store, std::int64_t sample_id) {
    auto sample = store.get_sample(sample_id);
    if (!sample) return std::nullopt;
    JobSnapshot out{
        jobs::snapshot_from_checkpoint(std::string(sample->packing.begin(), sample->packing.end())),
        "sample " + std::to_string(sample_id)};
    if (sample->job_id) out.source += " (made by job " + std::to_string(*sample->job_id) + ")";
    return out;
}

/// The sample a test's spec names: {"id": N} or {"job": N} (that job's sample).
std::optional<std::int64_t> spec_sample(db::Store& store, const std::string& spec_json) {
    const auto spec = nlohmann::json::parse(spec_json, nullptr, false);
    if (!spec.is_object() || !spec.contains("sample") || !spec["sample"].is_object())
        return std::nullopt;
    const auto& s = spec["sample"];
    if (s.contains("id") && s["id"].is_number_integer()) return s["id"].get<std::int64_t>();
    if (s.contains("job") && s["job"].is_number_integer()) {
        const auto made = store.samples_of_job(s["job"].get<std::int64_t>());
        if (!made.empty()) return made.back();
    }
    return std::nullopt;
}

} // namespace

std::optional<JobSnapshot> job_snapshot(db::Store& store, const db::JobRow& job, std::string& why) {
    if (job.has_checkpoint)
        if (auto blob = store.load_checkpoint(job.id))
            return JobSnapshot{
                jobs::snapshot_from_job_state(std::string(blob->begin(), blob->end())),
                "checkpoint of job " + std::to_string(job.id)};
    const auto made = store.samples_of_job(job.id);
    if (!made.empty()) return from_sample(store, made.back());
    if (auto id = spec_sample(store, job.spec_json)) {
        if (auto s = from_sample(store, *id)) {
            s->source += ", the sample job " + std::to_string(job.id) + " started from";
            return s;
        }
    }
    why = "job " + std::to_string(job.id) + " (" + std::string(db::to_string(job.state)) +
          ") has no stored sample or checkpoint yet: a running job has one after its first "
          "checkpoint, a generation job once done";
    return std::nullopt;
}

} // namespace vsl::service
