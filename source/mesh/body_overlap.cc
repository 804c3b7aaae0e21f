#include <algorithm>
#include <array>
#include <cmath>
#include <hyfrac/mesh/body_overlap.h>
#include <limits>

namespace hyfrac
{
  using dealii::Point;
  using dealii::Tensor;

  namespace
  {
    struct Box
    {
      Point<3> lower, upper;

      bool
      meets(const Box &other, const double margin) const
      {
        for (unsigned int d = 0; d < 3; ++d)
          if (lower[d] > other.upper[d] + margin
              || other.lower[d] > upper[d] + margin)
            return false;
        return true;
      }

      bool
      contains(const Point<3> &p, const double margin) const
      {
        for (unsigned int d = 0; d < 3; ++d)
          if (p[d] < lower[d] - margin || p[d] > upper[d] + margin)
            return false;
        return true;
      }

      /// Distance of @p p from the box (0 inside).
      double
      distance(const Point<3> &p) const
      {
        double s = 0;
        for (unsigned int d = 0; d < 3; ++d)
        {
          const double out = std::max({lower[d] - p[d], p[d] - upper[d], 0.0});
          s += out * out;
        }
        return std::sqrt(s);
      }
    };

    template <typename Points>
    Box
    box_of(const Points &points)
    {
      Box b;
      for (unsigned int d = 0; d < 3; ++d)
      {
        b.lower[d] = std::numeric_limits<double>::max();
        b.upper[d] = -std::numeric_limits<double>::max();
      }
      for (const Point<3> &p : points)
        for (unsigned int d = 0; d < 3; ++d)
        {
          b.lower[d] = std::min(b.lower[d], p[d]);
          b.upper[d] = std::max(b.upper[d], p[d]);
        }
      return b;
    }

    /// The faces of a mesh that only one of its cells has.
    std::vector<std::array<unsigned int, 3>>
    boundary_faces(const BodyMesh &mesh)
    {
      using Face = std::array<unsigned int, 3>;
      std::vector<Face> faces;
      faces.reserve(4 * mesh.cells.size());
      for (const auto &c : mesh.cells)
        for (unsigned int m = 0; m < 4; ++m)
        {
          Face f{{c[(m + 1) % 4], c[(m + 2) % 4], c[(m + 3) % 4]}};
          std::sort(f.begin(), f.end());
          faces.push_back(f);
        }
      std::sort(faces.begin(), faces.end());
      std::vector<Face> boundary;
      for (std::size_t i = 0; i < faces.size(); ++i)
        if ((i + 1 == faces.size() || faces[i + 1] != faces[i])
            && (i == 0 || faces[i - 1] != faces[i]))
          boundary.push_back(faces[i]);
      return boundary;
    }

    /// Distance of @p p from the triangle (a, b, c): from its plane where
    /// the projection falls inside, otherwise from the nearest edge.
    double
    distance_to_triangle(const Point<3> &p,
                         const Point<3> &a,
                         const Point<3> &b,
                         const Point<3> &c)
    {
      const auto segment = [&](const Point<3> &u, const Point<3> &v)
      {
        const Tensor<1, 3> e  = v - u;
        const double       ee = e * e;
        const double t = ee > 0 ? std::clamp(((p - u) * e) / ee, 0.0, 1.0) : 0;
        return (p - (u + t * e)).norm();
      };
      const Tensor<1, 3> n  = cross_product_3d(b - a, c - a);
      const double       nn = n * n;
      if (nn > 0)
      {
        // Barycentric weights of the projection, from the sub-triangles'
        // areas against the normal.
        const Tensor<1, 3> q  = p - a;
        const double       wb = (cross_product_3d(q, c - a) * n) / nn;
        const double       wc = (cross_product_3d(b - a, q) * n) / nn;
        if (wb >= 0 && wc >= 0 && wb + wc <= 1)
          return std::abs(q * n) / std::sqrt(nn);
      }
      return std::min({segment(a, b), segment(b, c), segment(c, a)});
    }

    /// The smallest barycentric weight of @p p in the tetrahedron: > 0
    /// strictly inside.
    double
    smallest_weight(const Point<3>                &p,
                    const std::array<Point<3>, 4> &v,
                    const double                   volume)
    {
      double smallest = 1;
      for (unsigned int k = 0; k < 4; ++k)
      {
        std::array<Point<3>, 4> w = v;
        w[k]                      = p;
        smallest
          = std::min(smallest, signed_volume(w[0], w[1], w[2], w[3]) / volume);
      }
      return smallest;
    }

    /// Items (points, triangles) by the cells of a uniform grid over their
    /// boxes that each box meets: each is found from any of those cells.
    class BoxGrid
    {
    public:
      BoxGrid(const std::vector<Box> &items, double spacing)
          : box(items.front())
      {
        for (const Box &b : items)
          for (unsigned int d = 0; d < 3; ++d)
          {
            box.lower[d] = std::min(box.lower[d], b.lower[d]);
            box.upper[d] = std::max(box.upper[d], b.upper[d]);
          }
        // At most a few cells per item: coarser where the items are few.
        while (!set_cells(spacing, 8 * items.size() + 64))
          spacing *= 1.25;
        // Counting sort of the items by the cells they meet.
        start.assign(n_cells() + 1, 0);
        for_cells(items, [&](std::size_t, std::size_t c) { ++start[c + 1]; });
        for (std::size_t c = 0; c < n_cells(); ++c)
          start[c + 1] += start[c];
        order.resize(start.back());
        std::vector<std::size_t> next(start.begin(), start.end() - 1);
        for_cells(items,
                  [&](std::size_t i, std::size_t c) { order[next[c]++] = i; });
      }

      /// Calls @p f with the index of every item in the cells @p b meets
      /// (an item once per such cell).
      template <typename F>
      void
      for_items_near(const Box &b, const F &f) const
      {
        if (!box.meets(b, 0))
          return;
        const auto lo = index_of(b.lower), hi = index_of(b.upper);
        for (unsigned int z = lo[2]; z <= hi[2]; ++z)
          for (unsigned int y = lo[1]; y <= hi[1]; ++y)
          {
            const std::size_t row = (std::size_t(z) * n[1] + y) * n[0];
            for (std::size_t i = start[row + lo[0]]; i < start[row + hi[0] + 1];
                 ++i)
              f(order[i]);
          }
      }

      /// The grid's box: nothing is farther from a point than its far
      /// corner.
      const Box &
      bounds() const
      {
        return box;
      }

    private:
      bool
      set_cells(const double spacing, const std::size_t most)
      {
        for (unsigned int d = 0; d < 3; ++d)
        {
          const double extent = box.upper[d] - box.lower[d];
          n[d]                = static_cast<unsigned int>(
            std::max(1.0, std::min(std::ceil(extent / spacing), 1024.0)));
          step[d] = extent > 0 ? n[d] / extent : 0;
        }
        return n_cells() <= most;
      }

      std::size_t
      n_cells() const
      {
        return std::size_t(n[0]) * n[1] * n[2];
      }

      template <typename F>
      void
      for_cells(const std::vector<Box> &items, const F &f) const
      {
        for (std::size_t i = 0; i < items.size(); ++i)
        {
          const auto lo = index_of(items[i].lower),
                     hi = index_of(items[i].upper);
          for (unsigned int z = lo[2]; z <= hi[2]; ++z)
            for (unsigned int y = lo[1]; y <= hi[1]; ++y)
              for (unsigned int x = lo[0]; x <= hi[0]; ++x)
                f(i, (std::size_t(z) * n[1] + y) * n[0] + x);
        }
      }

      std::array<unsigned int, 3>
      index_of(const Point<3> &p) const
      {
        std::array<unsigned int, 3> c;
        for (unsigned int d = 0; d < 3; ++d)
        {
          const double x = std::floor((p[d] - box.lower[d]) * step[d]);
          c[d] = static_cast<unsigned int>(std::clamp(x, 0.0, n[d] - 1.0));
        }
        return c;
      }

      Box                         box;
      std::array<unsigned int, 3> n;
      std::array<double, 3>       step;
      std::vector<std::size_t>    start, order;
    };

    /// The boundary nodes of @p inner that lie in a cell of @p outer, on
    /// its faces included (each once): inside @p outer, or on its boundary.
    std::vector<Point<3>>
    nodes_within(const BodyMesh &inner,
                 const BodyMesh &outer,
                 const Box      &outer_box,
                 const double    margin)
    {
      std::vector<Point<3>> candidates;
      std::vector<Box>      points;
      for (std::size_t v = 0; v < inner.vertices.size(); ++v)
        if (inner.vertex_on_boundary[v]
            && outer_box.contains(inner.vertices[v], margin))
        {
          candidates.push_back(inner.vertices[v]);
          points.push_back({inner.vertices[v], inner.vertices[v]});
        }
      if (candidates.empty())
        return {};
      const BoxGrid     grid(points, outer.summary.typical_altitude);
      std::vector<bool> within(candidates.size(), false);
      for (const auto &c : outer.cells)
      {
        const std::array<Point<3>, 4> v{{outer.vertices[c[0]],
                                         outer.vertices[c[1]],
                                         outer.vertices[c[2]],
                                         outer.vertices[c[3]]}};
        const double volume = signed_volume(v[0], v[1], v[2], v[3]);
        // On a face (of the cell, or behind it by rounding) counts: a node
        // on an interior face of the body is inside it, and one on its
        // boundary has depth 0.
        grid.for_items_near(box_of(v),
                            [&](const std::size_t i)
                            {
                              if (!within[i]
                                  && smallest_weight(candidates[i], v, volume)
                                       >= -1e-9)
                                within[i] = true;
                            });
      }
      std::vector<Point<3>> result;
      for (std::size_t i = 0; i < candidates.size(); ++i)
        if (within[i])
          result.push_back(candidates[i]);
      return result;
    }

    /// Distance of each of @p points from the nearest boundary face of
    /// @p mesh; the largest, and where.
    std::pair<double, Point<3>>
    deepest_of(const std::vector<Point<3>> &points, const BodyMesh &mesh)
    {
      const auto       faces = boundary_faces(mesh);
      std::vector<Box> boxes;
      boxes.reserve(faces.size());
      for (const auto &f : faces)
        boxes.push_back(box_of(std::array<Point<3>, 3>{
          {mesh.vertices[f[0]], mesh.vertices[f[1]], mesh.vertices[f[2]]}}));
      const double  h = mesh.summary.typical_altitude;
      const BoxGrid grid(boxes, h);
      const double  farthest
        = (grid.bounds().upper - grid.bounds().lower).norm();
      std::pair<double, Point<3>> deepest{0, Point<3>()};
      for (const Point<3> &p : points)
      {
        // A face nearer than r meets the box of half-width r about p, so
        // the nearest found within r is the nearest of all.
        double nearest = std::numeric_limits<double>::max();
        for (double r = h; nearest > r; r *= 2)
        {
          const Tensor<1, 3> half{{r, r, r}};
          grid.for_items_near(
            {p - half, p + half},
            [&](const std::size_t k)
            {
              if (boxes[k].distance(p) < nearest)
                nearest
                  = std::min(nearest,
                             distance_to_triangle(p,
                                                  mesh.vertices[faces[k][0]],
                                                  mesh.vertices[faces[k][1]],
                                                  mesh.vertices[faces[k][2]]));
            });
          if (r > 2 * farthest + grid.bounds().distance(p))
            break; // every face has been seen
        }
        if (nearest > deepest.first)
          deepest = {nearest, p};
      }
      return deepest;
    }
  } // namespace

  BodyOverlap
  deepest_body_overlap(const std::vector<BodyMesh> &meshes, const double margin)
  {
    std::vector<Box> boxes;
    for (const BodyMesh &m : meshes)
      boxes.push_back(box_of(m.vertices));
    BodyOverlap overlap;
    for (unsigned int p = 0; p < meshes.size(); ++p)
      for (unsigned int q = 0; q < meshes.size(); ++q)
        if (p != q && boxes[p].meets(boxes[q], margin))
        {
          const auto inside
            = nodes_within(meshes[p], meshes[q], boxes[q], margin);
          if (inside.empty())
            continue;
          const auto [depth, node] = deepest_of(inside, meshes[q]);
          if (depth > overlap.depth)
            overlap = {depth, p, q, node};
        }
    return overlap;
  }
} // namespace hyfrac
