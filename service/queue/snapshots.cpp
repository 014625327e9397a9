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

std::string stored_source(const db::JobRow& job, const db::SnapshotInfo& s) {
    return std::string(s.end ? "end state" : "snapshot") + " at record " +
           std::to_string(s.record) + " of job " + std::to_string(job.id);
}

std::optional<JobSnapshot> from_stored(db::Store& store, const db::JobRow& job,
                                       const db::SnapshotInfo& info) {
    const auto row = store.get_snapshot(job.id, info.record);
    if (!row) return std::nullopt;
    return JobSnapshot{jobs::decode_snapshot(std::string(row->data.begin(), row->data.end())),
                       stored_source(job, info)};
}

} // namespace

std::optional<JobSnapshot> job_snapshot(db::Store& store, const db::JobRow& job, std::string& why) {
    if (job.has_checkpoint)
        if (auto blob = store.load_checkpoint(job.id))
            return JobSnapshot{
                jobs::snapshot_from_job_state(std::string(blob->begin(), blob->end())),
                "checkpoint of job " + std::to_string(job.id)};
    const auto stored = store.list_snapshots(job.id);
    if (!stored.empty())
        if (auto s = from_stored(store, job, stored.back())) return s;
    const auto made = store.samples_of_job(job.id);
    if (!made.empty()) return from_sample(store, made.back());
    if (auto id = spec_sample(store, job.spec_json)) {
        if (auto s = from_sample(store, *id)) {
            s->source += ", the sample job " + std::to_string(job.id) + " started from";
            return s;
        }
    }
    why = "job " + std::to_string(job.id) + " (" + std::string(db::to_string(job.state)) +
          ") has no stored sample, snapshot or checkpoint yet: a running test has one once it "
          "starts loading (its first snapshot) or after its first checkpoint, a generation job "
          "once done";
    return std::nullopt;
}

std::vector<SnapshotEntry> job_snapshots(db::Store& store, const db::JobRow& job,
                                         std::string& why) {
    std::vector<SnapshotEntry> out;
    for (const db::SnapshotInfo& s : store.list_snapshots(job.id))
        out.push_back({s, stored_source(job, s)});
    if (!out.empty()) return out;
    // nothing stored along a test: the one state there is, read once to name its source
    if (auto s = job_snapshot(store, job, why)) out.push_back({std::nullopt, s->source});
    return out;
}

SnapshotView snapshot_view(db::Store& store, const db::JobRow& job,
                           const std::vector<SnapshotEntry>& entries, std::size_t index) {
    auto load = [&](const SnapshotEntry& e) {
        std::string why;
        auto s = e.stored ? from_stored(store, job, *e.stored) : job_snapshot(store, job, why);
        // gone between the list and the read (a job deleted): as if never there
        if (!s)
            throw std::out_of_range("job " + std::to_string(job.id) + ": " + e.source +
                                    " is no longer stored");
        return std::move(*s);
    };
    SnapshotView v{load(entries.at(index)), {}};
    if (index == 0) {
        v.displacement.assign(v.snap.snapshot.position.size(), Vec3::Zero());
    } else {
        v.displacement = jobs::displacement_since(load(entries.front()).snapshot, v.snap.snapshot);
    }
    return v;
}

} // namespace vsl::service
