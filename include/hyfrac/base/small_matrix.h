#ifndef hyfrac_base_small_matrix_h
#define hyfrac_base_small_matrix_h

/**
 * @file
 * Plain 3x3 matrix arithmetic on row-major arrays for the element kernels.
 *
 * The hot loops of the explicit solver run over flat arrays; deal.II's
 * Tensor would do the same arithmetic, but these few inline functions keep
 * the kernels free of any abstraction the compiler might fail to see
 * through, and make the floating-point operation order explicit (so every
 * thread and every rank computes bit-identical element results).
 */

#include <array>
#include <cmath>

// The kernels need these inlined whatever the compiler's size heuristics say.
#define HYFRAC_INLINE inline __attribute__((always_inline))

namespace hyfrac
{
  /// A 3x3 matrix, row-major: m[3 * i + j] is the entry (i, j). The entry
  /// type is double, or a vector of doubles when a kernel works on several
  /// elements at once (one element per lane).
  template <typename T>
  using Mat3T = std::array<T, 9>;

  /// A symmetric 3x3 matrix in Voigt order (xx, yy, zz, xy, yz, xz).
  template <typename T>
  using Sym3T = std::array<T, 6>;

  using Mat3 = Mat3T<double>;
  using Sym3 = Sym3T<double>;

  namespace small_matrix
  {
    /// The adjugate (transposed cofactor matrix) of @p a, so that
    /// a adj(a) = det(a) I, with the determinant returned in @p det.
    template <typename T>
    HYFRAC_INLINE Mat3T<T>
                  adjugate(const Mat3T<T> &a, T &det)
    {
      const Mat3T<T> c = {{a[4] * a[8] - a[5] * a[7],
                           a[2] * a[7] - a[1] * a[8],
                           a[1] * a[5] - a[2] * a[4],
                           a[5] * a[6] - a[3] * a[8],
                           a[0] * a[8] - a[2] * a[6],
                           a[2] * a[3] - a[0] * a[5],
                           a[3] * a[7] - a[4] * a[6],
                           a[1] * a[6] - a[0] * a[7],
                           a[0] * a[4] - a[1] * a[3]}};
      det              = a[0] * c[0] + a[1] * c[3] + a[2] * c[6];
      return c;
    }

    template <typename T>
    HYFRAC_INLINE Mat3T<T>
                  multiply(const Mat3T<T> &a, const Mat3T<T> &b)
    {
      Mat3T<T> c;
      for (unsigned int i = 0; i < 3; ++i)
        for (unsigned int j = 0; j < 3; ++j)
          c[3 * i + j] = a[3 * i] * b[j] + a[3 * i + 1] * b[3 + j]
                         + a[3 * i + 2] * b[6 + j];
      return c;
    }

    /// The symmetric matrix a s a^T, scaled by @p factor.
    template <typename T>
    HYFRAC_INLINE Sym3T<T>
    push_forward(const Mat3T<T> &a, const Sym3T<T> &s, const T factor)
    {
      // t = a s, with s expanded from Voigt storage
      const T s00 = s[0], s11 = s[1], s22 = s[2], s01 = s[3], s12 = s[4],
              s02 = s[5];
      Mat3T<T> t;
      for (unsigned int i = 0; i < 3; ++i)
      {
        t[3 * i + 0] = a[3 * i] * s00 + a[3 * i + 1] * s01 + a[3 * i + 2] * s02;
        t[3 * i + 1] = a[3 * i] * s01 + a[3 * i + 1] * s11 + a[3 * i + 2] * s12;
        t[3 * i + 2] = a[3 * i] * s02 + a[3 * i + 1] * s12 + a[3 * i + 2] * s22;
      }
      const auto row_dot = [&](unsigned int i, unsigned int j)
      {
        return t[3 * i] * a[3 * j] + t[3 * i + 1] * a[3 * j + 1]
               + t[3 * i + 2] * a[3 * j + 2];
      };
      return {{factor * row_dot(0, 0),
               factor * row_dot(1, 1),
               factor * row_dot(2, 2),
               factor * row_dot(0, 1),
               factor * row_dot(1, 2),
               factor * row_dot(0, 2)}};
    }

    /// The double contraction s : t of two symmetric matrices.
    template <typename T>
    HYFRAC_INLINE T
    contract(const Sym3T<T> &s, const Sym3T<T> &t)
    {
      return s[0] * t[0] + s[1] * t[1] + s[2] * t[2]
             + 2.0 * (s[3] * t[3] + s[4] * t[4] + s[5] * t[5]);
    }

    template <typename T>
    HYFRAC_INLINE T
    trace(const Sym3T<T> &s)
    {
      return s[0] + s[1] + s[2];
    }

    /// max(a, b), lane by lane for vectors.
    template <typename T>
    HYFRAC_INLINE T
    maximum(const T a, const T b)
    {
      return a > b ? a : b;
    }

    inline double
    von_mises(const Sym3 &s)
    {
      const double d0 = s[0] - s[1], d1 = s[1] - s[2], d2 = s[2] - s[0];
      return std::sqrt(0.5 * (d0 * d0 + d1 * d1 + d2 * d2)
                       + 3.0 * (s[3] * s[3] + s[4] * s[4] + s[5] * s[5]));
    }
  } // namespace small_matrix
} // namespace hyfrac

#endif
