// SIMD packs for the kernels of one instruction set: a pack of `lanes` doubles (GCC vector
// extensions), its comparison mask, and the few operations the kernels need that the
// extensions do not spell (square root, min and max, lane masks, record loads). Included by
// kernel/body.hpp once per instruction set, inside VSL_KERNEL_NS: no include guard on purpose.

namespace vsl {

namespace VSL_KERNEL_NS {

constexpr int lanes = VSL_KERNEL_LANES;
/// A pack of `lanes` doubles and the matching comparison mask (all ones or all zeros per lane).
using Pd = double __attribute__((vector_size(8 * lanes)));
using Pm = std::int64_t __attribute__((vector_size(8 * lanes)));

inline Pd splat(double x) {
    return Pd{} + x;
}
inline Pd psqrt(Pd x) {
#if VSL_KERNEL_LANES == 8
    return _mm512_sqrt_pd(x);
#elif VSL_KERNEL_LANES == 4
    return _mm256_sqrt_pd(x);
#else
    return _mm_sqrt_pd(x);
#endif
}
/// |x| by clearing the sign bit, as std::abs (|-0| = +0).
inline Pd pabs(Pd x) {
    return (Pd)((Pm)x & (Pm{} + 0x7fffffffffffffffLL));
}
/// m ? a : b per lane.
inline Pd select(Pm m, Pd a, Pd b) {
    return (Pd)(((Pm)a & m) | ((Pm)b & ~m));
}
/// Whether any lane, or every lane, of a mask is set.
inline int lane_bits(Pm m) {
#if VSL_KERNEL_LANES == 8
    return _mm512_movepi64_mask((__m512i)m);
#elif VSL_KERNEL_LANES == 4
    return _mm256_movemask_pd((__m256d)m);
#else
    return _mm_movemask_pd((__m128d)m);
#endif
}
inline bool any(Pm m) {
    return lane_bits(m) != 0;
}
inline bool all(Pm m) {
    return lane_bits(m) == (1 << lanes) - 1;
}
/// std::min(a, b) = (b < a ? b : a) and std::max(0.0, a) = (0 < a ? a : 0) lane by lane, NaN
/// and signed zeros included: MINPD/MAXPD return their second operand unless the first wins.
inline Pd pmin_of(Pd a, Pd b) { // std::min(a, b)
#if VSL_KERNEL_LANES == 8
    return _mm512_min_pd(b, a);
#elif VSL_KERNEL_LANES == 4
    return _mm256_min_pd(b, a);
#else
    return _mm_min_pd(b, a);
#endif
}
inline Pd pmax0(Pd a) { // std::max(0.0, a)
#if VSL_KERNEL_LANES == 8
    return _mm512_max_pd(a, Pd{});
#elif VSL_KERNEL_LANES == 4
    return _mm256_max_pd(a, Pd{});
#else
    return _mm_max_pd(a, Pd{});
#endif
}

/// std::max(a, b) = (a < b ? b : a) lane by lane.
inline Pd pmax_of(Pd a, Pd b) {
    return select(a < b, b, a);
}
/// 0, 1, ..., lanes - 1.
inline Pm lane_index() {
    Pm m{};
    for (int l = 0; l < lanes; ++l) m[l] = l;
    return m;
}

/// Three coordinates, each a double or a pack.
template <class T>
struct V3 {
    T x, y, z;
};
template <class T>
inline V3<T> operator+(const V3<T>& a, const V3<T>& b) {
    return {a.x + b.x, a.y + b.y, a.z + b.z};
}
template <class T>
inline V3<T> operator-(const V3<T>& a, const V3<T>& b) {
    return {a.x - b.x, a.y - b.y, a.z - b.z};
}
template <class T>
inline V3<T> operator*(T s, const V3<T>& a) {
    return {s * a.x, s * a.y, s * a.z};
}
/// Sums x, y, z from left to right, as Eigen's dot() and squaredNorm() on a Vec3.
template <class T>
inline T dot(const V3<T>& a, const V3<T>& b) {
    return a.x * b.x + a.y * b.y + a.z * b.z;
}
template <class T>
inline V3<T> cross(const V3<T>& a, const V3<T>& b) {
    return {a.y * b.z - a.z * b.y, a.z * b.x - a.x * b.z, a.x * b.y - a.y * b.x};
}

using PV = V3<Pd>;
inline double abs_of(double x) {
    return std::abs(x);
}
inline Pd abs_of(Pd x) {
    return pabs(x);
}

/// sign(x) as static_cast<double>((x > 0) - (x < 0)), for a double or a pack.
inline double sign_of(double x) {
    return (x > 0 ? 1.0 : 0.0) - (x < 0 ? 1.0 : 0.0);
}
inline Pd sign_of(Pd x) {
    return select(x > 0, splat(1.0), Pd{}) - select(x < 0, splat(1.0), Pd{});
}

inline Pd load(const double* p) {
    Pd v;
    std::memcpy(&v, p, sizeof v);
    return v;
}
inline void store(double* p, Pd v) {
    std::memcpy(p, &v, sizeof v);
}

#if VSL_KERNEL_LANES >= 4
/// The records rec[idx[0..3]] as an x, a y and a z pack: each record's three doubles in one
/// masked load (the fourth lane is not read, so an array's last record is safe), turned by two
/// unpacks and two lane swaps.
/// Four doubles, as __m256d without its may_alias attribute, which a template argument drops.
using P4 = double __attribute__((vector_size(32)));
template <class I>
inline V3<P4> load_xyz4(const Vec3* rec, const I* idx) {
    const __m256i first3 = _mm256_setr_epi64x(-1, -1, -1, 0);
    const __m256d r0 = _mm256_maskload_pd(rec[idx[0]].data(), first3);
    const __m256d r1 = _mm256_maskload_pd(rec[idx[1]].data(), first3);
    const __m256d r2 = _mm256_maskload_pd(rec[idx[2]].data(), first3);
    const __m256d r3 = _mm256_maskload_pd(rec[idx[3]].data(), first3);
    const __m256d xz01 = _mm256_unpacklo_pd(r0, r1), y01 = _mm256_unpackhi_pd(r0, r1);
    const __m256d xz23 = _mm256_unpacklo_pd(r2, r3), y23 = _mm256_unpackhi_pd(r2, r3);
    return {_mm256_permute2f128_pd(xz01, xz23, 0x20), _mm256_permute2f128_pd(y01, y23, 0x20),
            _mm256_permute2f128_pd(xz01, xz23, 0x31)};
}
#endif

/// `lanes` records of three doubles (x y z, as a Vec3 array) from three consecutive packs:
/// component `Comp` of record l is element 3 l + Comp of the packs a, b, c taken end to end.
template <int Comp>
inline Pd unzip(Pd a, Pd b, Pd c) {
    Pm from_ab{}, from_c{};
    for (int l = 0; l < lanes; ++l) {
        const int e = 3 * l + Comp;
        from_ab[l] = e < 2 * lanes ? e : 0;
        from_c[l] = e < 2 * lanes ? l : lanes + (e - 2 * lanes);
    }
    return __builtin_shuffle(__builtin_shuffle(a, b, from_ab), c, from_c);
}
/// Pack k (0, 1, 2) of the records whose components are x, y, z, the inverse of unzip.
template <int K>
inline Pd zip(const PV& v) {
    Pm from_xy{}, from_z{};
    for (int e = 0; e < lanes; ++e) {
        const int g = K * lanes + e, l = g / 3, comp = g % 3;
        from_xy[e] = comp == 0 ? l : (comp == 1 ? lanes + l : 0);
        from_z[e] = comp == 2 ? lanes + l : e;
    }
    return __builtin_shuffle(__builtin_shuffle(v.x, v.y, from_xy), v.z, from_z);
}
inline PV load_records(const double* p) {
    const Pd a = load(p), b = load(p + lanes), c = load(p + 2 * lanes);
    return {unzip<0>(a, b, c), unzip<1>(a, b, c), unzip<2>(a, b, c)};
}
inline void store_records(double* p, const PV& v) {
    store(p, zip<0>(v));
    store(p + lanes, zip<1>(v));
    store(p + 2 * lanes, zip<2>(v));
}
inline V3<double> load_records_1(const double* p) {
    return {p[0], p[1], p[2]};
}
inline void store_records_1(double* p, const V3<double>& v) {
    p[0] = v.x;
    p[1] = v.y;
    p[2] = v.z;
}

} // namespace VSL_KERNEL_NS

} // namespace vsl
