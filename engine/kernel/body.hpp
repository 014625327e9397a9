// The kernels for one pack width, included by contact_kernel.hpp once per instruction set with
// VSL_KERNEL_LANES (doubles per pack) and VSL_KERNEL_NS (a namespace for their helpers)
// defined, and, for a wider set, inside a #pragma GCC target region: every function defined in
// the files included here is compiled for that set, while the Eigen and library code they call
// keeps the default one. No include guard on purpose.
#include "engine/kernel/simd.hpp"

#include "engine/kernel/active_list.hpp"
#include "engine/kernel/contact_law.hpp"
#include "engine/kernel/motion_kernel.hpp"
#include "engine/kernel/pair_search.hpp"

namespace vsl {

/// One block of pairs: pass 1 (pair_search.hpp) lists its touching contacts, pass 2
/// (contact_law.hpp) runs the law on them.
template <>
struct ContactKernel<VSL_KERNEL_LANES> {
    template <bool Rolling, bool Eq4, bool Adhesion, bool Energy>
    static ContactBlockSums block(const ContactStep& u, std::size_t b, std::size_t begin) {
        namespace detail = VSL_KERNEL_NS;
        using Law = detail::LawOf<Rolling, Eq4, Adhesion>;
        const Law law = Law::from(*u.params, u.dt);
        // The sums in a local, not in the caller's return slot (memory that the kernel's stores
        // might alias, as far as the compiler knows), copied out at the end.
        ContactBlockSums acc;
        acc.begin = begin;
        detail::ActiveList a;
        detail::pair_search<Energy>(law, u, b, begin, a, acc);
        detail::law_pass<Energy>(law, u, b, a, acc);
        ContactBlockSums sums = acc;
        return sums;
    }
};

} // namespace vsl
