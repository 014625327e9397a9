// libFuzzer target: the job-spec parser. Any input must give either problems or a spec whose
// canonical form parses again without problems to the same canonical form; nothing may crash,
// throw or trip the sanitizer.
#include "jobs/json_text.hpp"
#include "jobs/spec.hpp"

#include <cstdint>
#include <cstdlib>

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    // the service's reader: nesting checked before nlohmann parses
    nlohmann::json j;
    try {
        j = vsl::jobs::parse_json_text(std::string_view(reinterpret_cast<const char*>(data), size));
    } catch (const vsl::jobs::JsonTextError&) {
        return 0;
    }
    std::vector<vsl::jobs::Problem> problems;
    const vsl::jobs::JobSpec spec = vsl::jobs::parse_spec(j, problems);
    for (const auto& p : problems)
        if (p.message.empty()) std::abort(); // every problem says what is wrong
    if (!problems.empty()) return 0;
    const nlohmann::json canonical = vsl::jobs::canonical_spec(spec);
    std::vector<vsl::jobs::Problem> again;
    const vsl::jobs::JobSpec spec2 = vsl::jobs::parse_spec(canonical, again);
    if (!again.empty()) std::abort();
    if (vsl::jobs::canonical_spec(spec2) != canonical) std::abort();
    return 0;
}
