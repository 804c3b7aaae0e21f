#ifndef hyfrac_base_lanes_h
#define hyfrac_base_lanes_h

/**
 * @file
 * Four elements at a time: a GCC vector of four doubles (one element per
 * lane; AVX2 with -march=native, pairs of SSE2 registers otherwise) and the
 * few operations that let one templated piece of code run on a double or on
 * four lanes alike. Comparisons give a mask (bool, or a vector of 64-bit
 * integers); select(), any(), all() and for_lanes() work on both. Branches
 * of the scalar code become selects, so a lane computes what the scalar
 * code would; rare cases (a pow() outside a series' range) go to scalar
 * code lane by lane.
 *
 * Why not deal.II's VectorizedArray: the kernels need what it does not
 * offer as one operation: a mask type and selects between lanes on it,
 * 64-bit integer lanes (keys, indices) beside the doubles, shuffles
 * across lanes (the narrow phase's reduction of four candidates), and
 * transposing loads and stores of four records of four doubles, which
 * GCC's vector extension gives as plain expressions the compiler
 * schedules. The width is fixed at four, the width of the development
 * machine's AVX2 registers; with SSE2 only, each vector is two registers.
 */

#include <cmath>
#ifdef __AVX__
#include <immintrin.h>
#endif
#include <hyfrac/base/small_matrix.h>
#include <type_traits>
#include <utility>

namespace hyfrac
{
  namespace lanes
  {
    typedef double Lanes __attribute__((vector_size(4 * sizeof(double))));
    constexpr unsigned int n_lanes = 4;
    /// Four 64-bit integers: the type of a mask of Lanes.
    typedef long long Integers
      __attribute__((vector_size(4 * sizeof(long long))));

    HYFRAC_INLINE Integers
    splat_integer(const long long value)
    {
      return Integers{value, value, value, value};
    }

    /// What a comparison of two T gives.
    template <typename T>
    using Mask = decltype(std::declval<T>() > std::declval<T>());

    /// Whether T is one value (double, or the bool mask of a double)
    /// rather than lanes.
    template <typename T>
    constexpr bool is_scalar = std::is_arithmetic_v<T>;

    template <typename T>
    HYFRAC_INLINE T
    splat(const double value)
    {
      if constexpr (is_scalar<T>)
        return value;
      else
        return T{value, value, value, value};
    }

    template <typename T>
    HYFRAC_INLINE T
    select(const Mask<T> mask, const T a, const T b)
    {
      return mask ? a : b;
    }

    template <typename M>
    HYFRAC_INLINE bool
    any(const M mask)
    {
      if constexpr (std::is_same_v<M, bool>)
        return mask;
      else
        return (mask[0] | mask[1] | mask[2] | mask[3]) != 0;
    }

    template <typename M>
    HYFRAC_INLINE bool
    all(const M mask)
    {
      if constexpr (std::is_same_v<M, bool>)
        return mask;
      else
        return (mask[0] & mask[1] & mask[2] & mask[3]) != 0;
    }

    /// The mask of T with only lane @p l set.
    template <typename T>
    HYFRAC_INLINE Mask<T>
                  lane_mask(const unsigned int l)
    {
      if constexpr (is_scalar<T>)
        return (void)l, true;
      else
      {
        Mask<T> m = splat<T>(0.0) > splat<T>(1.0);
        m[l]      = -1;
        return m;
      }
    }

    /// Lane @p l of @p x (the value itself for a double).
    template <typename T>
    HYFRAC_INLINE double
    get(const T &x, const unsigned int l)
    {
      if constexpr (is_scalar<T>)
        return (void)l, x;
      else
        return x[l];
    }

    /// T from @p get(l) of every lane l, built in registers: a vector
    /// written lane by lane through memory and then read whole waits for
    /// the stores (no store forwarding), which cost the element kernel a
    /// tenth of its time.
    template <typename T, typename Get>
    HYFRAC_INLINE T
    from_lanes(const Get &get)
    {
      if constexpr (is_scalar<T>)
        return get(0u);
      else
        return T{get(0u), get(1u), get(2u), get(3u)};
    }

    /// The 4x4 transpose out[f][l] = in[l][f], in registers.
    HYFRAC_INLINE void
    transpose(const Lanes in[4], Lanes out[4])
    {
      using Index        = Integers;
      const Lanes low01  = __builtin_shuffle(in[0], in[1], Index{0, 4, 2, 6});
      const Lanes high01 = __builtin_shuffle(in[0], in[1], Index{1, 5, 3, 7});
      const Lanes low23  = __builtin_shuffle(in[2], in[3], Index{0, 4, 2, 6});
      const Lanes high23 = __builtin_shuffle(in[2], in[3], Index{1, 5, 3, 7});
      out[0]             = __builtin_shuffle(low01, low23, Index{0, 1, 4, 5});
      out[1]             = __builtin_shuffle(high01, high23, Index{0, 1, 4, 5});
      out[2]             = __builtin_shuffle(low01, low23, Index{2, 3, 6, 7});
      out[3]             = __builtin_shuffle(high01, high23, Index{2, 3, 6, 7});
    }

    /// Four consecutive doubles from each of four records (at @p a to
    /// @p d), one record per lane: out[f] = {a[f], b[f], c[f], d[f]}.
    /// Whole-record loads and a transpose in registers; lane-by-lane loads
    /// go through the stack, where the wide reload stalls on store
    /// forwarding.
    HYFRAC_INLINE void
    transpose_load(const double *const a,
                   const double *const b,
                   const double *const c,
                   const double *const d,
                   Lanes               out[4])
    {
      Lanes row[n_lanes];
      __builtin_memcpy(&row[0], a, sizeof(Lanes));
      __builtin_memcpy(&row[1], b, sizeof(Lanes));
      __builtin_memcpy(&row[2], c, sizeof(Lanes));
      __builtin_memcpy(&row[3], d, sizeof(Lanes));
      transpose(row, out);
    }

    /// Two consecutive doubles from @p low and two from @p high: {low[0],
    /// low[1], high[0], high[1]}, in two loads (through memory lane by
    /// lane, the wide reload waits on the stores).
    HYFRAC_INLINE Lanes
    pair_load(const double *const low, const double *const high)
    {
#ifdef __AVX__
      return reinterpret_cast<Lanes>(
        _mm256_set_m128d(_mm_loadu_pd(high), _mm_loadu_pd(low)));
#else
      return Lanes{low[0], low[1], high[0], high[1]};
#endif
    }

    /// The mirror of transpose_load(): lane l of the four @p in to the
    /// four consecutive doubles at the l-th of @p a to @p d, one store each
    /// (not sixteen of single lanes, each extracted first).
    HYFRAC_INLINE void
    transpose_store(const Lanes   in[4],
                    double *const a,
                    double *const b,
                    double *const c,
                    double *const d)
    {
      Lanes row[n_lanes];
      transpose(in, row);
      __builtin_memcpy(a, &row[0], sizeof(Lanes));
      __builtin_memcpy(b, &row[1], sizeof(Lanes));
      __builtin_memcpy(c, &row[2], sizeof(Lanes));
      __builtin_memcpy(d, &row[3], sizeof(Lanes));
    }
    template <typename T>
    HYFRAC_INLINE void
    set(T &x, const unsigned int l, const double value)
    {
      if constexpr (is_scalar<T>)
        (void)l, x = value;
      else
        x[l] = value;
    }

    /// Calls @p f(l) for every lane l where @p mask is set.
    template <typename M, class F>
    HYFRAC_INLINE void
    for_lanes(const M mask, const F &f)
    {
      if constexpr (std::is_same_v<M, bool>)
      {
        if (mask)
          f(0U);
      }
      else
        for (unsigned int l = 0; l < n_lanes; ++l)
          if (mask[l])
            f(l);
    }

    template <typename T>
    HYFRAC_INLINE T
    abs(const T x)
    {
      return select<T>(x < 0, -x, x);
    }

    template <typename T>
    HYFRAC_INLINE T
    min(const T a, const T b)
    {
      return select<T>(a < b, a, b);
    }

    template <typename T>
    HYFRAC_INLINE T
    max(const T a, const T b)
    {
      return select<T>(a > b, a, b);
    }

    /// The lanes where @p mask (of Lanes) is set, bit l for lane l.
    template <typename M>
    HYFRAC_INLINE unsigned int
    bits(const M mask)
    {
#ifdef __AVX__
      // One instruction (the lane loop extracts, shifts and ors each lane).
      return static_cast<unsigned int>(
        _mm256_movemask_pd(reinterpret_cast<__m256d>(mask)));
#else
      unsigned int b = 0;
      for (unsigned int l = 0; l < n_lanes; ++l)
        b |= unsigned(mask[l] & 1) << l;
      return b;
#endif
    }

    template <typename T>
    HYFRAC_INLINE T
    sqrt(const T x)
    {
      if constexpr (is_scalar<T>)
        return std::sqrt(x);
#ifdef __AVX__
      // One instruction for four lanes (std::sqrt per lane is four calls
      // that may set errno, which keeps the compiler from vectorising).
      else
        return reinterpret_cast<T>(
          _mm256_sqrt_pd(reinterpret_cast<__m256d>(x)));
#else
      else
        return T{std::sqrt(x[0]),
                 std::sqrt(x[1]),
                 std::sqrt(x[2]),
                 std::sqrt(x[3])};
#endif
    }

    /**
     * e^x for |x| <= 700: 2^k e^r with k = round(x / ln 2), r = x - k ln 2
     * in two parts (Cody and Waite), e^r by its Taylor polynomial to r^12
     * (|r| <= 0.35: truncation below 1e-16 relative), 2^k from the exponent
     * bits. Within 2e-16 of std::exp, and vectorised.
     */
    template <typename T>
    HYFRAC_INLINE T
    exp(const T x)
    {
      if constexpr (is_scalar<T>)
        return std::exp(x);
      else
      {
        const T y = min(max(x, splat<T>(-700.0)), splat<T>(700.0));
        const T k = __builtin_convertvector(
          __builtin_convertvector(y * 1.4426950408889634 + 0.5
                                    - (y < 0 ? splat<T>(1.0) : splat<T>(0.0)),
                                  Integers),
          T);
        const T r = (y - k * 0.693145751953125) - k * 1.4286068203094173e-06;
        T       p = splat<T>(1.0 / 479001600);
        for (const double c : {1.0 / 39916800,
                               1.0 / 3628800,
                               1.0 / 362880,
                               1.0 / 40320,
                               1.0 / 5040,
                               1.0 / 720,
                               1.0 / 120,
                               1.0 / 24,
                               1.0 / 6,
                               0.5,
                               1.0,
                               1.0})
          p = p * r + c;
        const Integers bits = (__builtin_convertvector(k, Integers) + 1023)
                              << 52;
        T scale;
        __builtin_memcpy(&scale, &bits, sizeof(scale));
        return p * scale;
      }
    }
  } // namespace lanes
} // namespace hyfrac

#endif
