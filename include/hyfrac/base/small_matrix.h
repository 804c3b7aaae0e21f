#ifndef hyfrac_base_small_matrix_h
#define hyfrac_base_small_matrix_h

/**
 * @file
 * The small dense algebra of hyfrac: 3-vectors and 3x3 matrices on plain
 * arrays, row-major, for the kernels (templates on the entry type: double
 * or a lane vector of doubles, base/lanes.h) and for the geometry around
 * them (fracture frames, fragment surfaces).
 *
 * The hot loops of the explicit solver run over flat arrays; deal.II's
 * Tensor would do the same arithmetic, but these few inline functions keep
 * the kernels free of any abstraction the compiler might fail to see
 * through, work on lanes as on doubles, and make the floating-point
 * operation order explicit (so every thread and every rank computes
 * bit-identical element results). Code that is not hot and has no lanes
 * (parameters, set-up, tests) uses deal.II's Tensor.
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
  using Vec3 = std::array<double, 3>;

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

    /// e x f over three coordinates, on doubles or on lanes.
    template <typename T>
    void
    cross(const T *e, const T *f, T *out)
    {
      out[0] = e[1] * f[2] - e[2] * f[1];
      out[1] = e[2] * f[0] - e[0] * f[2];
      out[2] = e[0] * f[1] - e[1] * f[0];
    }

    /// a . b over three coordinates, in this one order of operations
    /// wherever it is used (contact relies on it: a point at a plane's own
    /// vertex is exactly on the plane).
    template <typename T, typename U>
    HYFRAC_INLINE T
    dot3(const T *a, const U *b)
    {
      return a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
    }

    inline Vec3
    minus(const Vec3 &a, const Vec3 &b)
    {
      return {{a[0] - b[0], a[1] - b[1], a[2] - b[2]}};
    }

    inline Vec3
    cross(const Vec3 &a, const Vec3 &b)
    {
      Vec3 c;
      cross(a.data(), b.data(), c.data());
      return c;
    }

    inline double
    dot(const Vec3 &a, const Vec3 &b)
    {
      return dot3(a.data(), b.data());
    }

    inline double
    norm(const Vec3 &a)
    {
      return std::sqrt(dot(a, a));
    }

    /// det(m), by the first row's cofactors.
    inline double
    determinant(const Mat3 &m)
    {
      return m[0] * (m[4] * m[8] - m[5] * m[7])
             - m[1] * (m[3] * m[8] - m[5] * m[6])
             + m[2] * (m[3] * m[7] - m[4] * m[6]);
    }

    /// The inverse of @p m; @p m must be regular.
    inline Mat3
    inverse(const Mat3 &m)
    {
      const double inv_det = 1 / determinant(m);
      return {{(m[4] * m[8] - m[5] * m[7]) * inv_det,
               (m[2] * m[7] - m[1] * m[8]) * inv_det,
               (m[1] * m[5] - m[2] * m[4]) * inv_det,
               (m[5] * m[6] - m[3] * m[8]) * inv_det,
               (m[0] * m[8] - m[2] * m[6]) * inv_det,
               (m[2] * m[3] - m[0] * m[5]) * inv_det,
               (m[3] * m[7] - m[4] * m[6]) * inv_det,
               (m[1] * m[6] - m[0] * m[7]) * inv_det,
               (m[0] * m[4] - m[1] * m[3]) * inv_det}};
    }

    /**
     * The rotation R of the polar decomposition F = R U of a matrix with
     * positive determinant, by Higham's scaled Newton iteration
     * R <- (g R + R^-T / g) / 2, which converges quadratically from any
     * such F. A matrix that is singular or inverted (det <= 0) has no
     * meaningful rotation: the identity is returned.
     */
    inline Mat3
    polar_rotation(const Mat3 &f)
    {
      Mat3 r = f;
      if (!(determinant(r) > 0))
        return {{1, 0, 0, 0, 1, 0, 0, 0, 1}};
      for (unsigned int iteration = 0; iteration < 30; ++iteration)
      {
        const Mat3 inv = inverse(r);
        // Scaling by the determinant's cube root speeds up the first steps.
        const double g      = 1 / std::cbrt(std::abs(determinant(r)));
        double       change = 0;
        for (unsigned int i = 0; i < 3; ++i)
          for (unsigned int j = 0; j < 3; ++j)
          {
            const double next = 0.5 * (g * r[3 * i + j] + inv[3 * j + i] / g);
            change += std::abs(next - r[3 * i + j]);
            r[3 * i + j] = next;
          }
        if (change < 1e-15)
          break;
      }
      return r;
    }
  } // namespace small_matrix
} // namespace hyfrac

#endif
