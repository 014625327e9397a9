#include "service/slurm/job_folder.hpp"

#include "engine/byte_stream.hpp"

#include <cerrno>
#include <cstring>
#include <fcntl.h>
#include <fstream>
#include <sstream>
#include <unistd.h>

namespace vsl::service {

namespace fs = std::filesystem;

namespace {

// "VSLOUT01" as a little-endian word: an output file, and its format's version.
constexpr std::uint64_t output_magic = 0x3130'54554f4c5356ull;
constexpr std::uint64_t sample_magic = 0x3130'4d41534c5356ull;   // "VSLSAM01"
constexpr std::uint64_t snapshot_magic = 0x3130'504e534c5356ull; // "VSLSNP01"

[[noreturn]] void fail_io(const std::string& what, const fs::path& path) {
    throw std::runtime_error(what + " " + path.string() + ": " + std::strerror(errno));
}

void check_magic(ByteReader& in, std::uint64_t magic, const char* what) {
    if (in.get<std::uint64_t>() != magic)
        throw std::runtime_error(std::string("not a vsl ") + what + " file (or another version)");
}

} // namespace

JobFolder JobFolder::of_job(const fs::path& root, std::int64_t id) {
    return {root / ("job-" + std::to_string(id))};
}

fs::path JobFolder::sample(std::int64_t sample_id) const {
    return dir / ("sample-" + std::to_string(sample_id) + ".bin");
}

fs::path JobFolder::job_sample(std::int64_t job_id) const {
    return dir / ("sample-of-job-" + std::to_string(job_id) + ".bin");
}

fs::path JobFolder::snapshot(std::int64_t record) const {
    return snapshots() / ("record-" + std::to_string(record) + ".bin");
}

void write_file_atomic(const fs::path& path, const std::string& bytes) {
    const fs::path tmp = path.string() + ".tmp." + std::to_string(::getpid());
    const int fd = ::open(tmp.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
    if (fd < 0) fail_io("cannot create", tmp);
    std::size_t done = 0;
    while (done < bytes.size()) {
        const ssize_t n = ::write(fd, bytes.data() + done, bytes.size() - done);
        if (n < 0 && errno == EINTR) continue;
        if (n < 0) {
            ::close(fd);
            fail_io("cannot write", tmp);
        }
        done += static_cast<std::size_t>(n);
    }
    // Data on disk before the rename makes it visible: a node crash leaves the old file whole.
    if (::fsync(fd) != 0 || ::close(fd) != 0) fail_io("cannot flush", tmp);
    if (::rename(tmp.c_str(), path.c_str()) != 0) fail_io("cannot rename into", path);
}

std::optional<std::string> read_file_if_exists(const fs::path& path) {
    std::error_code ec;
    if (!fs::exists(path, ec)) return std::nullopt;
    std::ifstream in(path, std::ios::binary);
    if (!in) fail_io("cannot read", path);
    std::ostringstream s;
    s << in.rdbuf();
    return s.str();
}

std::string encode_output(const jobs::JobOutput& out) {
    ByteWriter w;
    w.put(output_magic);
    w.put_string(out.summary.dump());
    w.put<std::uint64_t>(out.series.size());
    for (const jobs::Series& s : out.series) {
        w.put_string(s.name);
        w.put<std::uint64_t>(s.columns.size());
        for (const std::string& c : s.columns) w.put_string(c);
        w.put<std::uint64_t>(s.data.size());
        for (const std::vector<double>& column : s.data) w.put_vector(column);
    }
    w.put<std::uint8_t>(out.sample ? 1 : 0);
    if (out.sample) w.put_string(encode_sample(*out.sample));
    return w.take();
}

jobs::JobOutput decode_output(const std::string& bytes) {
    ByteReader in(bytes);
    check_magic(in, output_magic, "result");
    jobs::JobOutput out;
    out.summary = nlohmann::json::parse(in.get_string());
    const auto series = in.get<std::uint64_t>();
    for (std::uint64_t i = 0; i < series; ++i) {
        jobs::Series s;
        s.name = in.get_string();
        const auto columns = in.get<std::uint64_t>();
        for (std::uint64_t c = 0; c < columns; ++c) s.columns.push_back(in.get_string());
        const auto data = in.get<std::uint64_t>();
        for (std::uint64_t c = 0; c < data; ++c) s.data.push_back(in.get_vector<double>());
        out.series.push_back(std::move(s));
    }
    if (in.get<std::uint8_t>() != 0) out.sample = decode_sample(in.get_string());
    if (!in.at_end()) throw std::runtime_error("a result file with trailing bytes");
    return out;
}

std::string encode_sample(const jobs::SampleOutput& sample) {
    ByteWriter w;
    w.put(sample_magic);
    w.put_string(sample.meta.dump());
    w.put_string(sample.state);
    return w.take();
}

jobs::SampleOutput decode_sample(const std::string& bytes) {
    ByteReader in(bytes);
    check_magic(in, sample_magic, "sample");
    jobs::SampleOutput s;
    s.meta = nlohmann::json::parse(in.get_string());
    s.state = in.get_string();
    if (!in.at_end()) throw std::runtime_error("a sample file with trailing bytes");
    return s;
}

std::string encode_snapshot(const jobs::SnapshotOutput& s) {
    ByteWriter w;
    w.put(snapshot_magic);
    w.put<std::int64_t>(s.record);
    w.put(s.axial_strain);
    w.put(s.time_s);
    w.put<std::uint8_t>(s.end ? 1 : 0);
    w.put_string(s.bytes);
    return w.take();
}

jobs::SnapshotOutput decode_snapshot_file(const std::string& bytes) {
    ByteReader in(bytes);
    check_magic(in, snapshot_magic, "snapshot");
    jobs::SnapshotOutput s;
    s.record = in.get<std::int64_t>();
    s.axial_strain = in.get<double>();
    s.time_s = in.get<double>();
    s.end = in.get<std::uint8_t>() != 0;
    s.bytes = in.get_string();
    if (!in.at_end()) throw std::runtime_error("a snapshot file with trailing bytes");
    return s;
}

jobs::Progress read_progress(const std::string& text) {
    const nlohmann::json j = nlohmann::json::parse(text);
    jobs::Progress p;
    p.fraction = j.value("fraction", 0.0);
    p.eta_s = j.value("eta_s", -1.0);
    p.stage = j.value("stage", "");
    return p;
}

std::string progress_text(const jobs::Progress& p) {
    return nlohmann::json{{"fraction", p.fraction}, {"eta_s", p.eta_s}, {"stage", p.stage}}.dump();
}

} // namespace vsl::service
