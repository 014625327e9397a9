#pragma once
// The folder of one job run by an external executor (Slurm), on storage that the service and
// the compute nodes share. It is the whole exchange between them: the service writes the spec
// (and a stored sample the job starts from) in; the task (`vsl task DIR`) writes its starts,
// progress, checkpoints and its verdict (result or failure) out. The task never opens the
// database; the service alone ingests what the folder holds. Every file a reader may see while
// it is being written is replaced atomically (write beside it, then rename).
#include "jobs/job_types.hpp"

#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>

namespace vsl::service {

struct JobFolder {
    std::filesystem::path dir;

    /// The job folder of job `id` under the executor's shared root.
    static JobFolder of_job(const std::filesystem::path& root, std::int64_t id);

    std::filesystem::path spec() const { return dir / "spec.json"; } ///< in: canonical spec
    std::filesystem::path sample(std::int64_t sample_id) const;      ///< in: a stored sample
    std::filesystem::path job_sample(std::int64_t job_id) const;     ///< in: the sample a job made
    std::filesystem::path checkpoint() const { return dir / "checkpoint.bin"; }
    std::filesystem::path progress() const { return dir / "progress.json"; }
    /// out while running: the series so far (encode_output of a JobOutput with series only)
    std::filesystem::path series() const { return dir / "series.bin"; }
    /// out while running: one file per snapshot of the test (encode_snapshot), by its record
    std::filesystem::path snapshots() const { return dir / "snapshots"; }
    std::filesystem::path snapshot(std::int64_t record) const;
    std::filesystem::path result() const { return dir / "result.bin"; }    ///< out: done
    std::filesystem::path failure() const { return dir / "failure.json"; } ///< out: failed
    std::filesystem::path starts() const { return dir / "starts"; } ///< one line per task start
    std::filesystem::path lock() const { return dir / "lock"; }     ///< held by the running task
};

/// Writes `bytes` to `path` through a temporary file beside it, flushed, then renamed over it:
/// readers see the old file or the new one, never a part. Throws std::runtime_error.
void write_file_atomic(const std::filesystem::path& path, const std::string& bytes);
/// The file's bytes; std::nullopt when it does not exist. Throws std::runtime_error otherwise.
std::optional<std::string> read_file_if_exists(const std::filesystem::path& path);

/// A job's output as bytes and back (summary JSON, series as raw float64, sample bytes), so
/// that what the service stores from a task equals what a local worker stores, bit for bit.
std::string encode_output(const jobs::JobOutput& out);
/// Throws std::runtime_error for bytes that are not an encoded output (or are truncated).
jobs::JobOutput decode_output(const std::string& bytes);

std::string encode_sample(const jobs::SampleOutput& sample);
jobs::SampleOutput decode_sample(const std::string& bytes);

std::string encode_snapshot(const jobs::SnapshotOutput& snapshot);
/// Throws std::runtime_error for bytes that are not an encoded snapshot.
jobs::SnapshotOutput decode_snapshot_file(const std::string& bytes);

/// What progress.json holds: the runner's last report.
jobs::Progress read_progress(const std::string& text);
std::string progress_text(const jobs::Progress& p);

} // namespace vsl::service
