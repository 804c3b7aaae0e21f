// The base-triangle frames of the surface reconstruction (equations 12-14,
// surface/triangle_frame.h) against the same construction on CGAL's Epick
// kernel (Exact_predicates_inexact_constructions_kernel), for the statement
// in doc/surface.md: on random triangles, how many frames differ, in which
// part and by how much, and the time per frame of each. Prints one line per
// repetition.
//
// Build and run: make surface-frames && ./surface-frames [triangles]

#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <hyfrac/surface/triangle_frame.h>
#include <random>
#include <vector>

namespace
{
  using Kernel = CGAL::Exact_predicates_inexact_constructions_kernel;
  using Point  = Kernel::Point_3;
  using Vector = Kernel::Vector_3;
  using hyfrac::Mat3;
  using hyfrac::Vec3;

  struct CgalFrame
  {
    Vec3   centre;
    Mat3   axes;
    double perimeter;
  };

  __attribute__((noinline)) CgalFrame
  cgal_frame(const Point &a, const Point &b, const Point &c)
  {
    const auto length
      = [](const Vector &v) { return std::sqrt(v.squared_length()); };
    const Point  m = CGAL::centroid(a, b, c);
    const Vector u = b - a, w = c - a;
    Vector       z = CGAL::cross_product(u, w), x = u;
    CgalFrame    f;
    f.centre       = {{m.x(), m.y(), m.z()}};
    f.perimeter    = length(u) + length(w) + length(c - b);
    x              = x / length(x);
    z              = z / length(z);
    const Vector y = CGAL::cross_product(z, x);
    f.axes = {{x.x(), x.y(), x.z(), y.x(), y.y(), y.z(), z.x(), z.y(), z.z()}};
    return f;
  }

  __attribute__((noinline)) hyfrac::TriangleFrame
  own_frame(const Vec3 &a, const Vec3 &b, const Vec3 &c)
  {
    return hyfrac::TriangleFrame(a, b, c);
  }
} // namespace

int
main(int argc, char **argv)
{
  const std::size_t n = argc > 1 ? std::strtoul(argv[1], nullptr, 10) : 2000000;
  std::mt19937_64   random(1);
  std::uniform_real_distribution<double> u(-1, 1);
  std::vector<Vec3>                      p(3 * n);
  std::vector<Point>                     q(3 * n);
  for (std::size_t i = 0; i < 3 * n; ++i)
  {
    p[i] = {{u(random), u(random), u(random)}};
    q[i] = Point(p[i][0], p[i][1], p[i][2]);
  }
  using Clock = std::chrono::steady_clock;
  for (unsigned int repetition = 0; repetition < 3; ++repetition)
  {
    double     sum_own = 0, sum_cgal = 0;
    const auto t0 = Clock::now();
    for (std::size_t i = 0; i < n; ++i)
      sum_own += own_frame(p[3 * i], p[3 * i + 1], p[3 * i + 2]).axes[4];
    const auto t1 = Clock::now();
    for (std::size_t i = 0; i < n; ++i)
      sum_cgal += cgal_frame(q[3 * i], q[3 * i + 1], q[3 * i + 2]).axes[4];
    const auto  t2   = Clock::now();
    std::size_t axes = 0, centres = 0, perimeters = 0;
    double      largest = 0; // relative, over the axes
    for (std::size_t i = 0; i < n; ++i)
    {
      const auto a = own_frame(p[3 * i], p[3 * i + 1], p[3 * i + 2]);
      const auto b = cgal_frame(q[3 * i], q[3 * i + 1], q[3 * i + 2]);
      axes += std::memcmp(&a.axes, &b.axes, sizeof a.axes) != 0;
      centres += std::memcmp(&a.centre, &b.centre, sizeof a.centre) != 0;
      perimeters += a.perimeter != b.perimeter;
      for (unsigned int k = 0; k < 9; ++k)
        largest = std::max(largest, std::abs(a.axes[k] - b.axes[k]));
    }
    const auto ns = [n](const Clock::duration d)
    { return std::chrono::duration<double, std::nano>(d).count() / n; };
    std::printf("frames: own %.1f ns, CGAL Epick %.1f ns per frame; of %zu, "
                "%zu differ in the axes (by %.2g at most), %zu in the centre, "
                "%zu in the perimeter (checksums %.6g, %.6g)\n",
                ns(t1 - t0),
                ns(t2 - t1),
                n,
                axes,
                largest,
                centres,
                perimeters,
                sum_own,
                sum_cgal);
  }
}
