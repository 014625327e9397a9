#pragma once
// The contact law of Sibille et al. (2021), Eqs. 1-12, as one inline pass over the pair list.
// Features are template parameters (after LAMMPS' eval<EVFLAG,...> and MercuryDPM's species):
// a scene without rolling, stress-dependent friction, adhesion or energy tracking compiles a
// kernel without them (kernel/contact_law.hpp composes the law from its parts). The kernel is
// chosen once per parameter change, never per contact, and sees the scene only through a
// ContactStep (scene.hpp).
//
// Each block of pairs is done in two passes. The first (kernel/pair_search.hpp) tests the
// block's touching contacts (from their slots, contact_list.hpp; four at a time with AVX2, each
// lane as the scalar test) and opens those that break (Eq. 11), then tests its pairs apart for a
// contact that forms, skipping those whose deadlines say they cannot touch yet; it packs the
// touching ones, in pair order, into a short list with their branch vector
// (kernel/active_list.hpp).
// The second (kernel/contact_law.hpp) runs the law on that list a few contacts at a time, one
// per lane of a SIMD pack (GCC vector extensions, kernel/simd.hpp), loading and storing history
// and outputs a pack at a time. Each lane does exactly the IEEE operations of the scalar law in
// the same order; the block's stress is summed in eight partial sums (contact k of the block
// into sum k mod 8, whatever the pack width) and its energies lane by lane in contact order, so
// the results are bit-identical for every pack width.
//
// The particle update of Scene::integrate (MotionKernel, kernel/motion_kernel.hpp) is compiled
// the same way, a pack of particles at a time.
//
// The build's instruction set gets ContactKernel<2> (SSE2; 4 lanes with -march=native on an AVX
// machine); on x86-64 ContactKernel<4> (AVX2) and ContactKernel<8> (AVX-512 F and DQ) are
// compiled as well, and the scene takes the widest its CPU has (after GROMACS' per-CPU kernels,
// here without changing a bit). No width uses FMA, which would round differently.
#include "engine/parallel.hpp"
#include "engine/scene.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <emmintrin.h>
#include <type_traits>
#include <vector>
#if defined(__x86_64__)
// GCC 12 warns that the intrinsics' _mm512_undefined_pd() "may be used uninitialized" wherever
// they are inlined (hundreds of times): the warning is the header's, not the kernel's.
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
#include <immintrin.h>
#pragma GCC diagnostic pop
#endif

// Marks pass 2's loop body for llvm-mca (bench/mca_law.sh), in the build of that script only.
#ifdef VSL_MCA
#define VSL_MCA_MARK(what) asm volatile("# LLVM-MCA-" what " law")
#else
#define VSL_MCA_MARK(what)
#endif

namespace vsl {
/// The contact law over one block of pairs, `Lanes` contacts at a time (kernel/body.hpp).
template <int Lanes>
struct ContactKernel;
/// The particle update, `Lanes` particles at a time (kernel/motion_kernel.hpp).
template <int Lanes>
struct MotionKernel;
} // namespace vsl

#ifdef __AVX__
#define VSL_KERNEL_BASE_LANES 4
#else
#define VSL_KERNEL_BASE_LANES 2
#endif
#define VSL_KERNEL_LANES VSL_KERNEL_BASE_LANES
#define VSL_KERNEL_NS kernel_base
#include "engine/kernel/body.hpp"
#undef VSL_KERNEL_NS
#undef VSL_KERNEL_LANES

#if defined(__x86_64__) && !defined(__AVX__)
#define VSL_HAVE_AVX2_KERNEL 1
#pragma GCC push_options
#pragma GCC target("avx2")
#define VSL_KERNEL_LANES 4
#define VSL_KERNEL_NS kernel_avx2
#include "engine/kernel/body.hpp"
#undef VSL_KERNEL_NS
#undef VSL_KERNEL_LANES
#pragma GCC pop_options

#define VSL_HAVE_AVX512_KERNEL 1
#pragma GCC push_options
#pragma GCC target("avx512f,avx512dq")
#define VSL_KERNEL_LANES 8
#define VSL_KERNEL_NS kernel_avx512
#include "engine/kernel/body.hpp"
#undef VSL_KERNEL_NS
#undef VSL_KERNEL_LANES
#pragma GCC pop_options
#endif
