#include "jobs/job_state.hpp"

#include "engine/byte_stream.hpp"
#include "engine/checkpoint.hpp"

#include <cmath>
#include <map>
#include <type_traits>

namespace vsl::jobs {

namespace {
// Format 1 kept the variables as a string -> double map; format 2 stores the typed fields of
// ProtocolVars, each under its name with its type and presence. Checkpoints of either may sit in
// a database when vsl is upgraded, and a job resumed from one must continue where it was.
constexpr std::uint64_t magic_map = 0x31'5453'424a'4c53ULL;   // "SLJBST1"
constexpr std::uint64_t magic_typed = 0x32'5453'424a'4c53ULL; // "SLJBST2"

enum VarKind : std::uint8_t { real = 0, count = 1 };

/// A stored variable, before it is given to its field.
struct StoredVar {
    VarKind kind = real;
    bool present = true;
    double real_value = 0;
    std::int64_t count_value = 0;
};

template <class T>
struct is_optional : std::false_type {};
template <class T>
struct is_optional<std::optional<T>> : std::true_type {};

template <class T>
constexpr VarKind kind_of() {
    return std::is_same_v<T, std::int64_t> ? count : real;
}

template <class T>
void put_value(ByteWriter& w, const T& x) {
    if constexpr (is_optional<T>::value) {
        w.put<std::uint8_t>(kind_of<typename T::value_type>());
        w.put<std::uint8_t>(x ? 1 : 0);
        w.put(x.value_or(typename T::value_type{}));
    } else {
        w.put<std::uint8_t>(kind_of<T>());
        w.put<std::uint8_t>(1);
        w.put(x);
    }
}

/// The value of a stored variable as a field of type T (not optional).
template <class T>
T value_as(const std::string& name, const StoredVar& s) {
    if constexpr (std::is_same_v<T, std::int64_t>) {
        if (s.kind == count) return s.count_value;
        // Format 1 held counts as doubles: exact integers, or the map was not one we wrote.
        if (!(std::trunc(s.real_value) == s.real_value && std::abs(s.real_value) < 0x1p62))
            throw std::runtime_error("job checkpoint: variable " + name + " holds " +
                                     std::to_string(s.real_value) + ", not a count");
        return static_cast<std::int64_t>(s.real_value);
    } else {
        if (s.kind != real)
            throw std::runtime_error("job checkpoint: variable " + name +
                                     " is stored as a count, expected a real");
        return s.real_value;
    }
}

/// Gives each stored variable to the field of its name, once; the fields not stored keep their
/// defaults (which are what format 1 read for an absent key). A name no field has would be lost
/// state: the checkpoint is refused.
void assign_vars(ProtocolVars& vars, std::map<std::string, StoredVar> stored) {
    for_each_var(vars, [&](const char* name, auto& field) {
        using T = std::remove_reference_t<decltype(field)>;
        const auto it = stored.find(name);
        if (it == stored.end()) return;
        if constexpr (is_optional<T>::value) {
            if (it->second.present)
                field = value_as<typename T::value_type>(name, it->second);
            else
                field.reset();
        } else {
            if (!it->second.present)
                throw std::runtime_error(std::string("job checkpoint: variable ") + name +
                                         " has no value");
            field = value_as<T>(name, it->second);
        }
        stored.erase(it);
    });
    if (!stored.empty())
        throw std::runtime_error("job checkpoint: unknown variable " + stored.begin()->first +
                                 " (written by another version of vsl?); the job cannot resume "
                                 "from it: run it again");
}

std::map<std::string, StoredVar> read_map_vars(ByteReader& r) {
    std::map<std::string, StoredVar> stored;
    const auto n = r.get<std::uint64_t>();
    for (std::uint64_t k = 0; k < n; ++k) {
        auto key = r.get_string();
        stored[key].real_value = r.get<double>();
    }
    return stored;
}

std::map<std::string, StoredVar> read_typed_vars(ByteReader& r) {
    std::map<std::string, StoredVar> stored;
    const auto n = r.get<std::uint64_t>();
    for (std::uint64_t k = 0; k < n; ++k) {
        auto key = r.get_string();
        StoredVar& s = stored[key];
        const auto kind = r.get<std::uint8_t>();
        if (kind != real && kind != count)
            throw std::runtime_error("job checkpoint: variable " + key + " has an unknown type");
        s.kind = static_cast<VarKind>(kind);
        s.present = r.get<std::uint8_t>() != 0;
        if (s.kind == count)
            s.count_value = r.get<std::int64_t>();
        else
            s.real_value = r.get<double>();
    }
    return stored;
}
} // namespace

Series& JobState::table(const std::string& name) {
    for (auto& s : series)
        if (s.name == name) return s;
    throw std::out_of_range("no series " + name);
}

std::string save_job_state(const JobState& s) {
    ByteWriter w;
    w.put(magic_typed);
    w.put<std::int32_t>(s.phase);
    std::uint64_t nv = 0;
    for_each_var(s.vars, [&](const char*, const auto&) { ++nv; });
    w.put(nv);
    for_each_var(s.vars, [&](const char* name, const auto& x) {
        w.put_string(name);
        put_value(w, x);
    });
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
    const auto magic = r.get<std::uint64_t>();
    if (magic != magic_map && magic != magic_typed)
        throw std::runtime_error("not a vsl job checkpoint");
    JobState s;
    s.phase = r.get<std::int32_t>();
    assign_vars(s.vars, magic == magic_map ? read_map_vars(r) : read_typed_vars(r));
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
