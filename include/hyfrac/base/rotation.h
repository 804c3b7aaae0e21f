#ifndef hyfrac_base_rotation_h
#define hyfrac_base_rotation_h

#include <array>
#include <cmath>

namespace hyfrac
{
  /// A 3x3 matrix, row-major: m[3 * i + j] = M_ij.
  using Matrix3 = std::array<double, 9>;

  inline double
  determinant(const Matrix3 &m)
  {
    return m[0] * (m[4] * m[8] - m[5] * m[7])
           - m[1] * (m[3] * m[8] - m[5] * m[6])
           + m[2] * (m[3] * m[7] - m[4] * m[6]);
  }

  /// The inverse of @p m; @p m must be regular.
  inline Matrix3
  inverse(const Matrix3 &m)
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

  inline Matrix3
  multiply(const Matrix3 &a, const Matrix3 &b)
  {
    Matrix3 c{};
    for (unsigned int i = 0; i < 3; ++i)
      for (unsigned int j = 0; j < 3; ++j)
        for (unsigned int k = 0; k < 3; ++k)
          c[3 * i + j] += a[3 * i + k] * b[3 * k + j];
    return c;
  }

  /**
   * The rotation R of the polar decomposition F = R U of a matrix with
   * positive determinant, by Higham's scaled Newton iteration
   * R <- (g R + R^-T / g) / 2, which converges quadratically from any such
   * F. A matrix that is singular or inverted (det <= 0) has no meaningful
   * rotation: the identity is returned.
   */
  inline Matrix3
  polar_rotation(const Matrix3 &f)
  {
    Matrix3 r = f;
    if (!(determinant(r) > 0))
      return {{1, 0, 0, 0, 1, 0, 0, 0, 1}};
    for (unsigned int iteration = 0; iteration < 30; ++iteration)
    {
      const Matrix3 inv = inverse(r);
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
} // namespace hyfrac

#endif
