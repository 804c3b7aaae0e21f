#ifndef hyfrac_surface_triangle_frame_h
#define hyfrac_surface_triangle_frame_h

#include <hyfrac/base/small_matrix.h>

namespace hyfrac
{
  /// The frame of a triangle (equations 12-14): centroid, axes N_x along
  /// the first edge, N_z normal, N_y = N_z x N_x (rows of @p axes), and
  /// perimeter. Plain doubles (small_matrix.h): the same bits as CGAL's
  /// Epick kernel would give (doc/surface.md).
  struct TriangleFrame
  {
    Vec3   centre;
    Mat3   axes;
    double perimeter;

    TriangleFrame(const Vec3 &a, const Vec3 &b, const Vec3 &c)
    {
      using namespace small_matrix;
      for (unsigned int d = 0; d < 3; ++d)
        centre[d] = (a[d] + b[d] + c[d]) / 3;
      const Vec3 u = minus(b, a), w = minus(c, a);
      perimeter       = norm(u) + norm(w) + norm(minus(c, b));
      Vec3         z  = cross(u, w);
      Vec3         x  = u;
      const double lx = norm(x), lz = norm(z);
      for (unsigned int d = 0; d < 3; ++d)
      {
        x[d] /= lx;
        z[d] /= lz;
      }
      const Vec3 y = cross(z, x);
      for (unsigned int d = 0; d < 3; ++d)
      {
        axes[d]     = x[d];
        axes[3 + d] = y[d];
        axes[6 + d] = z[d];
      }
    }
  };
} // namespace hyfrac

#endif
