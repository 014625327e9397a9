#pragma once
// The contact law of Sibille et al. (2021), Eqs. 1-12, as one inline pass over the pair list.
// Features are template parameters (after LAMMPS' eval<EVFLAG,...> and MercuryDPM's species):
// a scene without rolling, stress-dependent friction, adhesion or energy tracking compiles a
// kernel without them. The kernel is chosen once per parameter change, never per contact.
//
// Each block of pairs is done in two passes. The first, scalar, tests every pair for contact,
// opens the contacts that break (Eq. 11) and packs the touching ones into a short list with
// their branch vector. The second runs the law on that list a few contacts at a time, one per
// lane of a SIMD pack (GCC vector extensions). Each lane does exactly the IEEE operations of the
// scalar law in the same order, and the block sums (stress, energies) add the lanes in contact
// order, so the results are bit-identical to a scalar loop over the pairs, whatever the pack
// width.
//
// Two widths are compiled: ContactKernel<2> for the build's instruction set (SSE2, or 4 lanes
// with -march=native on an AVX machine), and on x86-64 ContactKernel<4> for AVX2, chosen at run
// time where the CPU has it (after LAMMPS' and GROMACS' per-CPU kernels, here without changing
// a bit). Neither width uses FMA, which would round differently.
#include "engine/parallel.hpp"
#include "engine/scene.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <emmintrin.h>
#if defined(__x86_64__)
#include <immintrin.h>
#endif

#ifdef __AVX__
#define VSL_KERNEL_BASE_LANES 4
#else
#define VSL_KERNEL_BASE_LANES 2
#endif
#define VSL_KERNEL_LANES VSL_KERNEL_BASE_LANES
#define VSL_KERNEL_NS kernel_base
#include "engine/contact_kernel_body.hpp"
#undef VSL_KERNEL_NS
#undef VSL_KERNEL_LANES

#if defined(__x86_64__) && !defined(__AVX__)
#define VSL_HAVE_AVX2_KERNEL 1
#pragma GCC push_options
#pragma GCC target("avx2")
#define VSL_KERNEL_LANES 4
#define VSL_KERNEL_NS kernel_avx2
#include "engine/contact_kernel_body.hpp"
#undef VSL_KERNEL_NS
#undef VSL_KERNEL_LANES
#pragma GCC pop_options
#endif
