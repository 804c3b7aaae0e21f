#ifndef hyfrac_contact_segment_geometry_h
#define hyfrac_contact_segment_geometry_h

#include <algorithm>
#include <cmath>
#include <hyfrac/base/lanes.h>
#include <hyfrac/base/small_matrix.h>
#include <limits>

namespace hyfrac
{
  /**
   * The geometry of a slave point against a master segment (a triangle of
   * the boundary surface): planes, dual vectors (barycentric weights as
   * dot products) and closest points. The broad phase (SegmentGrid), the
   * narrow phase and the listed frames of SurfaceContact all use these, so
   * that a point is tested against a plane in one order of operations
   * everywhere. On doubles, or on lanes of four (base/lanes.h).
   */
  namespace segment_geometry
  {
    /// Where a slave lies against a segment: its signed distance from the
    /// plane (< 0 behind), its distance in the plane beside the triangle
    /// ("lateral": 0 over it), and the barycentric weights of the closest
    /// point (over the triangle clamped but not yet normalised: only the
    /// chosen segment's are).
    struct Projection
    {
      double gap;
      double lateral;
      double weights[3];
    };

    using small_matrix::cross;
    using small_matrix::dot3;

    /// 1 / x, or 0 where x is not positive.
    template <typename T>
    T
    inverse_or_zero(const T x)
    {
      return lanes::select<T>(x > 0, 1 / x, T{});
    }

    /// The unit normal (b - a) x (c - a) / |...| of a triangle into @p n
    /// (0 if degenerate), with its edges u = b - a, w = c - a; returns
    /// twice its area. On doubles, or on lanes of four triangles.
    template <typename T>
    HYFRAC_INLINE T
    unit_normal(const T *a, const T *b, const T *c, T *u, T *w, T *n)
    {
      for (unsigned int d = 0; d < 3; ++d)
      {
        u[d] = b[d] - a[d];
        w[d] = c[d] - a[d];
      }
      cross(u, w, n);
      const T twice_area = lanes::sqrt(n[0] * n[0] + n[1] * n[1] + n[2] * n[2]);
      const T scale      = inverse_or_zero(twice_area);
      for (unsigned int d = 0; d < 3; ++d)
        n[d] *= scale;
      return twice_area;
    }

    /// The unit normal of the triangle (@p a, @p b, @p c) (zero if
    /// degenerate) and the dual vectors of its vertices b and c (see
    /// SegmentFrame), the corners given per coordinate: on
    /// doubles, or on lanes of four triangles.
    template <typename T>
    HYFRAC_INLINE void
    plane_and_duals(const T *a,
                    const T *b,
                    const T *c,
                    T       *normal,
                    T       *dual_b,
                    T       *dual_c)
    {
      T       u[3], w[3];
      const T scale = inverse_or_zero(unit_normal(a, b, c, u, w, normal));
      // w_b = (q x w) . n / 2A = q . (w x n) / 2A, w_c = q . (n x u) / 2A.
      cross(w, normal, dual_b);
      cross(normal, u, dual_c);
      for (unsigned int d = 0; d < 3; ++d)
      {
        dual_b[d] *= scale;
        dual_c[d] *= scale;
      }
    }

    /// The closest point of a triangle to a point beside it in its plane,
    /// into @p out's weights and lateral distance: @p proj is the point's
    /// projection and @p u, @p w the edges b - a, c - a, all relative to
    /// the vertex a.
    inline void
    closest_on_edges(const double *proj,
                     const double *u,
                     const double *w,
                     Projection   &out)
    {
      const double  origin[3] = {0, 0, 0};
      const double *corner[3] = {origin, u, w};
      double        best      = std::numeric_limits<double>::max();
      for (unsigned int e = 0; e < 3; ++e)
      {
        const double *from = corner[e], *to = corner[(e + 1) % 3];
        double        edge[3], along = 0, length2 = 0;
        for (unsigned int d = 0; d < 3; ++d)
        {
          edge[d] = to[d] - from[d];
          along += (proj[d] - from[d]) * edge[d];
          length2 += edge[d] * edge[d];
        }
        const double t  = std::clamp(along / length2, 0.0, 1.0);
        double       d2 = 0;
        for (unsigned int d = 0; d < 3; ++d)
        {
          const double r = proj[d] - from[d] - t * edge[d];
          d2 += r * r;
        }
        if (d2 < best)
        {
          best                     = d2;
          out.weights[e]           = 1 - t;
          out.weights[(e + 1) % 3] = t;
          out.weights[(e + 2) % 3] = 0;
        }
      }
      out.lateral = std::sqrt(best);
    }

    /// Whether a point with barycentric weights @p w lies, in the plane of
    /// a triangle, within sqrt(@p limit2) of the lines of the edges
    /// opposite its vertices of negative weight, from the dual vectors @p b
    /// and @p c of vertices 1 and 2 (vertex 0's is -(b + c)): the distance
    /// to such a line is -w_a h_a, and 1 / h_a is the length of a's dual
    /// vector. A necessary condition for being that near the triangle, at a
    /// fraction of the cost of the projection (and without a division).
    HYFRAC_INLINE bool
    beside_within(const double *b,
                  const double *c,
                  const double *w,
                  const double  limit2)
    {
      const double        d0[3] = {-b[0] - c[0], -b[1] - c[1], -b[2] - c[2]};
      const double *const d[3]  = {d0, b, c};
      for (unsigned int a = 0; a < 3; ++a)
        if (w[a] < 0)
        {
          const double length2
            = d[a][0] * d[a][0] + d[a][1] * d[a][1] + d[a][2] * d[a][2];
          if (w[a] * w[a] > limit2 * length2)
            return false;
        }
      return true;
    }
  } // namespace segment_geometry
} // namespace hyfrac

#endif
