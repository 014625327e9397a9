#include "jobs/job_state.hpp"

#include "engine/byte_stream.hpp"
#include "engine/checkpoint.hpp"

namespace vsl::jobs {

namespace {
constexpr std::uint64_t magic = 0x31'5453'424a'4c53ULL; // "SLJBST1"
}

Series& JobState::table(const std::string& name) {
    for (auto& s : series)
        if (s.name == name) return s;
    throw std::out_of_range("no series " + name);
}

std::string save_job_state(const JobState& s) {
    ByteWriter w;
    w.put(magic);
    w.put<std::int32_t>(s.phase);
    w.put<std::uint64_t>(s.v.size());
    for (const auto& [k, x] : s.v) {
        w.put_string(k);
        w.put(x);
    }
    w.put<std::uint64_t>(s.series.size());
    for (const auto& t : s.series) {
        w.put_string(t.name);
        w.put<std::uint64_t>(t.columns.size());
        for (std::size_t c = 0; c < t.columns.size(); ++c) {
            w.put_string(t.columns[c]);
            w.put_vector(t.data[c]);
        }
    }
    w.put_string(s.summary.dump());
    w.put<std::uint8_t>(s.scene ? 1 : 0);
    if (s.scene) w.put_string(save_checkpoint(*s.scene));
    w.put<std::uint8_t>(s.sample ? 1 : 0);
    if (s.sample) {
        w.put_string(s.sample->state);
        w.put_string(s.sample->meta.dump());
    }
    return w.take();
}

JobState load_job_state(const std::string& bytes) {
    ByteReader r(bytes);
    if (r.get<std::uint64_t>() != magic) throw std::runtime_error("not a vsl job checkpoint");
    JobState s;
    s.phase = r.get<std::int32_t>();
    const auto nv = r.get<std::uint64_t>();
    for (std::uint64_t k = 0; k < nv; ++k) {
        auto key = r.get_string();
        s.v[key] = r.get<double>();
    }
    const auto ns = r.get<std::uint64_t>();
    for (std::uint64_t k = 0; k < ns; ++k) {
        Series t;
        t.name = r.get_string();
        const auto nc = r.get<std::uint64_t>();
        for (std::uint64_t c = 0; c < nc; ++c) {
            t.columns.push_back(r.get_string());
            t.data.push_back(r.get_vector<double>());
        }
        s.series.push_back(std::move(t));
    }
    s.summary = nlohmann::json::parse(r.get_string());
    if (r.get<std::uint8_t>()) s.scene = std::make_unique<Scene>(load_checkpoint(r.get_string()));
    if (r.get<std::uint8_t>()) {
        SampleOutput o;
        o.state = r.get_string();
        o.meta = nlohmann::json::parse(r.get_string());
        s.sample = std::move(o);
    }
    return s;
}

} // namespace vsl::jobs
