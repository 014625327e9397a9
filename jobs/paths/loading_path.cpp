#include "jobs/paths/loading_path.hpp"

#include "jobs/element_test.hpp"
#include "jobs/job_types.hpp"

#include <string>

namespace vsl::jobs {

double LoadingPath::cycles(ElementTest& t) const {
    return double(t.vars().cyclic.half_cycles) / 2;
}

std::unique_ptr<LoadingPath> make_loading_path(TestKind kind) {
    switch (kind) {
    case TestKind::generate:
        break; // no loading path: the internal error below
    case TestKind::drained:
        return make_drained_path();
    case TestKind::undrained:
        return make_undrained_path();
    case TestKind::q_constant:
        return make_q_constant_path();
    case TestKind::cyclic_undrained:
        return make_cyclic_path();
    case TestKind::proportional:
        return make_proportional_path();
    case TestKind::circular:
        return make_circular_path();
    case TestKind::program:
        return make_program_path();
    }
    throw JobError("internal: unknown test kind " + std::to_string(static_cast<int>(kind)));
}

} // namespace vsl::jobs
