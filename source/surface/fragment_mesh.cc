#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Polygon_mesh_processing/angle_and_area_smoothing.h>
#include <CGAL/Polygon_mesh_processing/detect_features.h>
#include <CGAL/Polygon_mesh_processing/orientation.h>
#include <CGAL/Surface_mesh.h>
#include <CGAL/Surface_mesh_simplification/Policies/Edge_collapse/Bounded_normal_change_placement.h>
#include <CGAL/Surface_mesh_simplification/Policies/Edge_collapse/Constrained_placement.h>
#include <CGAL/Surface_mesh_simplification/Policies/Edge_collapse/Edge_length_cost.h>
#include <CGAL/Surface_mesh_simplification/Policies/Edge_collapse/Edge_length_stop_predicate.h>
#include <CGAL/Surface_mesh_simplification/Policies/Edge_collapse/Midpoint_placement.h>
#include <CGAL/Surface_mesh_simplification/edge_collapse.h>
#include <CGAL/boost/graph/helpers.h>
#include <hyfrac/surface/fragment_mesh.h>
#include <unordered_map>

namespace hyfrac
{
  namespace
  {
    using Kernel  = CGAL::Exact_predicates_inexact_constructions_kernel;
    using Point   = Kernel::Point_3;
    using Mesh    = CGAL::Surface_mesh<Point>;
    namespace PMP = CGAL::Polygon_mesh_processing;
    namespace SMS = CGAL::Surface_mesh_simplification;

    double
    signed_volume(const Mesh &m)
    {
      double volume = 0;
      for (const auto f : m.faces())
      {
        std::array<Point, 3> p;
        unsigned int         i = 0;
        for (const auto v : CGAL::vertices_around_face(m.halfedge(f), m))
          p[i++] = m.point(v);
        volume
          += CGAL::to_double(CGAL::scalar_product(
               p[0] - CGAL::ORIGIN,
               CGAL::cross_product(p[1] - CGAL::ORIGIN, p[2] - CGAL::ORIGIN)))
             / 6;
      }
      return volume;
    }

    using DamageMap = Mesh::Property_map<Mesh::Vertex_index, double>;

    /// The triangles of piece @p p of @p in.
    struct PieceTriangles
    {
      const FragmentSurfaces        &in;
      const FragmentSurfaces::Piece &piece;

      const std::array<unsigned int, 3> *
      begin() const
      {
        return in.triangles.data() + piece.first_triangle;
      }
      const std::array<unsigned int, 3> *
      end() const
      {
        return begin() + piece.n_triangles;
      }
    };

    /**
     * Piece @p p as a Surface_mesh with its points' damage; returns whether
     * it is one: every face could be added and each vertex has one fan of
     * faces. @p owner and @p vertex_of map the input's points to the
     * piece's vertices (owner[i] == p: point i is vertex_of[i]).
     */
    bool
    make_piece_mesh(const FragmentSurfaces          &in,
                    const unsigned int               p,
                    std::vector<unsigned int>       &owner,
                    std::vector<Mesh::Vertex_index> &vertex_of,
                    Mesh                            &m,
                    DamageMap                       &damage)
    {
      const FragmentSurfaces::Piece &piece = in.pieces[p];
      const PieceTriangles           triangles{in, piece};
      // The piece's points, in the order the triangles name them.
      m.reserve(piece.n_triangles / 2 + 2,
                3 * piece.n_triangles / 2,
                piece.n_triangles);
      for (const auto &tri : triangles)
        for (const unsigned int i : tri)
          if (owner[i] != p)
          {
            owner[i]             = p;
            vertex_of[i]         = m.add_vertex(Point(in.points[3 * i],
                                              in.points[3 * i + 1],
                                              in.points[3 * i + 2]));
            damage[vertex_of[i]] = in.point_damage[i];
          }
      for (const auto &tri : triangles)
        if (m.add_face(vertex_of[tri[0]], vertex_of[tri[1]], vertex_of[tri[2]])
            == Mesh::null_face())
          return false;
      // A vertex whose faces form two fans that meet only at it is not
      // manifold: walking around it from its halfedge misses a fan.
      std::vector<unsigned int> incident(m.number_of_vertices(), 0);
      for (const auto &tri : triangles)
        for (const unsigned int i : tri)
          ++incident[vertex_of[i].idx()];
      for (const auto v : m.vertices())
      {
        unsigned int around = 0;
        for (const auto f : CGAL::faces_around_target(m.halfedge(v), m))
          around += f != Mesh::null_face();
        if (around != incident[v.idx()])
          return false;
      }
      return true;
    }

    /**
     * A piece whose cells touch along an edge or at a vertex only (the
     * element rule's intact mesh has them): no Surface_mesh, but the soup
     * can still be closed and oriented, which the directed edges tell, and
     * enclose a volume. Its triangles are copied to @p out as they are.
     */
    PieceCheck
    check_and_copy_soup(const FragmentSurfaces        &in,
                        const FragmentSurfaces::Piece &piece,
                        FragmentSurfaces              &out)
    {
      std::unordered_map<std::uint64_t, int> directed;
      double                                 volume = 0;
      for (const auto &tri : PieceTriangles{in, piece})
      {
        for (unsigned int k = 0; k < 3; ++k)
        {
          const std::uint64_t a = tri[k], b = tri[(k + 1) % 3];
          directed[(a << 32) | b] += 1;
          directed[(b << 32) | a] -= 1;
        }
        const double *p0 = &in.points[3 * tri[0]];
        const double *p1 = &in.points[3 * tri[1]];
        const double *p2 = &in.points[3 * tri[2]];
        volume += (p0[0] * (p1[1] * p2[2] - p1[2] * p2[1])
                   - p0[1] * (p1[0] * p2[2] - p1[2] * p2[0])
                   + p0[2] * (p1[0] * p2[1] - p1[1] * p2[0]))
                  / 6;
      }
      PieceCheck check;
      check.closed = true;
      for (const auto &d : directed)
        check.closed = check.closed && d.second == 0;
      check.volume    = check.closed ? volume : 0;
      check.outward   = check.closed && volume > 0;
      check.triangles = piece.n_triangles;

      for (const auto &in_tri : PieceTriangles{in, piece})
      {
        std::array<unsigned int, 3> tri;
        for (unsigned int k = 0; k < 3; ++k)
        {
          const unsigned int i = in_tri[k];
          tri[k]               = out.point_damage.size();
          out.point_damage.push_back(in.point_damage[i]);
          for (unsigned int d = 0; d < 3; ++d)
            out.points.push_back(in.points[3 * i + d]);
        }
        out.triangles.push_back(tri);
      }
      return check;
    }

    /// Whether @p m is closed, outward and encloses a volume (manifold:
    /// whether it is known to be valid).
    PieceCheck
    check_mesh(const Mesh &m, const bool manifold)
    {
      PieceCheck check;
      check.manifold = manifold;
      check.closed   = CGAL::is_closed(m);
      check.volume   = check.closed ? signed_volume(m) : 0;
      check.outward
        = check.closed && check.volume > 0 && PMP::is_outward_oriented(m);
      check.triangles = m.number_of_faces();
      return check;
    }

    /// Simplifies and smooths a closed @p m, keeping its sharp edges.
    void
    simplify_and_smooth(Mesh &m, const SurfaceProcessing &processing)
    {
      if (!CGAL::is_closed(m))
        return;
      auto sharp
        = m.add_property_map<Mesh::Edge_index, bool>("e:sharp", false).first;
      PMP::detect_sharp_edges(m, processing.feature_angle, sharp);
      if (processing.simplification_length > 0)
      {
        const SMS::Edge_length_stop_predicate<double> stop(
          processing.simplification_length);
        const SMS::Constrained_placement<
          SMS::Bounded_normal_change_placement<SMS::Midpoint_placement<Mesh>>,
          decltype(sharp)>
          placement(sharp);
        SMS::edge_collapse(m,
                           stop,
                           CGAL::parameters::edge_is_constrained_map(sharp)
                             .get_cost(SMS::Edge_length_cost<Mesh>())
                             .get_placement(placement));
        m.collect_garbage();
      }
      if (processing.smoothing_iterations > 0)
        PMP::angle_and_area_smoothing(m,
                                      CGAL::parameters::number_of_iterations(
                                        processing.smoothing_iterations)
                                        .use_area_smoothing(false)
                                        .use_safety_constraints(true)
                                        .edge_is_constrained_map(sharp));
    }

    /// Appends the vertices and faces of @p m to @p out.
    void
    append_mesh(const Mesh &m, const DamageMap &damage, FragmentSurfaces &out)
    {
      std::vector<unsigned int> index(m.number_of_vertices());
      for (const auto v : m.vertices())
      {
        index[v.idx()] = out.point_damage.size();
        out.point_damage.push_back(damage[v]);
        const Point &x = m.point(v);
        out.points.insert(out.points.end(), {x.x(), x.y(), x.z()});
      }
      for (const auto f : m.faces())
      {
        std::array<unsigned int, 3> tri;
        unsigned int                k = 0;
        for (const auto v : CGAL::vertices_around_face(m.halfedge(f), m))
          tri[k++] = index[v.idx()];
        out.triangles.push_back(tri);
      }
    }
  } // namespace

  ProcessedSurfaces
  process_fragments(const FragmentSurfaces  &in,
                    const SurfaceProcessing &processing)
  {
    ProcessedSurfaces result;
    FragmentSurfaces &out   = result.surfaces;
    out.split_cases         = in.split_cases;
    result.triangles_before = in.triangles.size();
    std::vector<Mesh::Vertex_index> vertex_of(in.point_damage.size());
    std::vector<unsigned int>       owner(in.point_damage.size(), ~0u);
    const bool modify = processing.simplification_length > 0
                        || processing.smoothing_iterations > 0;

    for (unsigned int p = 0; p < in.pieces.size(); ++p)
    {
      Mesh      m;
      DamageMap damage
        = m.add_property_map<Mesh::Vertex_index, double>("v:damage").first;
      FragmentSurfaces::Piece processed = in.pieces[p];
      processed.first_triangle          = out.triangles.size();
      if (!make_piece_mesh(in, p, owner, vertex_of, m, damage))
        result.checks.push_back(check_and_copy_soup(in, in.pieces[p], out));
      else if (!modify)
        // As split: the mesh is valid by construction (every face added,
        // one fan per vertex).
        result.checks.push_back(check_mesh(m, true));
      else
      {
        simplify_and_smooth(m, processing);
        result.checks.push_back(check_mesh(m, CGAL::is_valid_polygon_mesh(m)));
        append_mesh(m, damage, out);
      }
      processed.n_triangles = out.triangles.size() - processed.first_triangle;
      out.pieces.push_back(processed);
    }
    // Nothing modified: the surfaces are the input's.
    if (!modify)
    {
      const std::vector<PieceCheck> checks = std::move(result.checks);
      result.surfaces                      = in;
      result.checks                        = checks;
    }
    result.triangles_after = result.surfaces.triangles.size();
    return result;
  }
} // namespace hyfrac
