#include <algorithm>
#include <cmath>
#include <deal.II/base/mpi.h>
#include <deal.II/base/parallel.h>
#include <hyfrac/base/all_gather.h>
#include <hyfrac/base/checkpoint_archive.h>
#include <hyfrac/contact/boundary_surface.h>
#include <hyfrac/contact/ground.h>
#include <hyfrac/contact/surface_contact.h>
#include <hyfrac/material/material_model.h>
#include <hyfrac/particles/particle_cloud.h>
#include <hyfrac/solid/solid_model.h>
#include <iostream>

namespace hyfrac
{
  using namespace dealii;

  namespace
  {
    constexpr std::uint64_t no_segment = ParticleCloud::no_surface;

    /// Where a point lies against a triangle (a, b, c): the signed distance
    /// from its plane along the unit normal (b - a) x (c - a), and the
    /// closest point of the triangle to its projection on that plane, as
    /// barycentric weights and the distance to it in the plane ("lateral":
    /// 0 when the projection is inside).
    struct Projection
    {
      double gap;
      double lateral;
      double weights[3];
      double normal[3];
    };

    void
    cross(const double *e, const double *f, double *out)
    {
      out[0] = e[1] * f[2] - e[2] * f[1];
      out[1] = e[2] * f[0] - e[0] * f[2];
      out[2] = e[0] * f[1] - e[1] * f[0];
    }

    /// The unit normal (b - a) x (c - a) / |...| of a triangle into @p n
    /// (0 if degenerate), with its edges u = b - a, w = c - a; returns
    /// twice its area.
    double
    unit_normal(const double *a,
                const double *b,
                const double *c,
                double       *u,
                double       *w,
                double       *n)
    {
      for (unsigned int d = 0; d < 3; ++d)
      {
        u[d] = b[d] - a[d];
        w[d] = c[d] - a[d];
      }
      cross(u, w, n);
      const double twice_area
        = std::sqrt(n[0] * n[0] + n[1] * n[1] + n[2] * n[2]);
      const double scale = twice_area > 0 ? 1 / twice_area : 0;
      for (unsigned int d = 0; d < 3; ++d)
        n[d] *= scale;
      return twice_area;
    }

    /// False for a degenerate triangle.
    bool
    project(const double *p,
            const double *a,
            const double *b,
            const double *c,
            Projection   &out)
    {
      double       u[3], w[3], q[3];
      double      *n          = out.normal;
      const double twice_area = unit_normal(a, b, c, u, w, n);
      if (!(twice_area > 0))
        return false;
      for (unsigned int d = 0; d < 3; ++d)
        q[d] = p[d] - a[d];
      out.gap = n[0] * q[0] + n[1] * q[1] + n[2] * q[2];
      double proj[3], to_b[3], to_c[3];
      for (unsigned int d = 0; d < 3; ++d)
      {
        proj[d] = q[d] - out.gap * n[d];
        to_b[d] = u[d] - proj[d];
        to_c[d] = w[d] - proj[d];
      }
      const auto signed_area = [&](const double *e1, const double *e2)
      {
        return n[0] * (e1[1] * e2[2] - e1[2] * e2[1])
               + n[1] * (e1[2] * e2[0] - e1[0] * e2[2])
               + n[2] * (e1[0] * e2[1] - e1[1] * e2[0]);
      };
      out.weights[0] = signed_area(to_b, to_c) / twice_area;
      out.weights[1] = signed_area(proj, w) / twice_area;
      out.weights[2] = 1 - out.weights[0] - out.weights[1];
      out.lateral    = 0;
      if (out.weights[0] >= 0 && out.weights[1] >= 0 && out.weights[2] >= 0)
        return true;
      // Outside: the closest point of the nearest edge (relative to a).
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
          d2 += std::pow(proj[d] - from[d] - t * edge[d], 2);
        if (d2 < best)
        {
          best                     = d2;
          out.weights[e]           = 1 - t;
          out.weights[(e + 1) % 3] = t;
          out.weights[(e + 2) % 3] = 0;
        }
      }
      out.lateral = std::sqrt(best);
      return true;
    }

    /// Runs @p work(begin, end, out) over fixed chunks of [0, n) on all
    /// threads and concatenates the outputs in chunk order: the same
    /// result on any number of threads.
    template <typename Item, typename Work>
    std::vector<Item>
    in_order(const std::size_t n, const Work &work)
    {
      constexpr std::size_t          chunk    = 512;
      const std::size_t              n_chunks = (n + chunk - 1) / chunk;
      std::vector<std::vector<Item>> parts(n_chunks);
      parallel::apply_to_subranges(
        std::size_t(0),
        n_chunks,
        [&](const std::size_t begin, const std::size_t end)
        {
          for (std::size_t k = begin; k < end; ++k)
            work(k * chunk, std::min(n, (k + 1) * chunk), parts[k]);
        },
        std::size_t(1));
      std::vector<Item> all;
      for (auto &part : parts)
        all.insert(all.end(), part.begin(), part.end());
      return all;
    }
  } // namespace


  void
  SurfaceContact::declare_parameters(ParameterHandler &prm)
  {
    prm.enter_subsection("Contact");
    prm.declare_entry(
      "Friction coefficient",
      "0.3",
      Patterns::Double(0),
      "Coulomb friction coefficient between the surfaces of bodies and of "
      "the pieces of a broken body (dimensionless).");
    prm.declare_entry(
      "Restitution coefficient",
      "1",
      Patterns::Double(0, 1),
      "Coefficient of restitution of the contact springs between surfaces "
      "(dimensionless; 1: no damping, the bodies' own elasticity decides the "
      "rebound).");
    prm.declare_entry(
      "Penalty factor",
      "0.1",
      Patterns::Double(0, 0.5),
      "kappa of the contact stiffness k = kappa mu / dt_e^2 (mu: the reduced "
      "mass of the slave and the contact point, dt_e: the stable step of the "
      "master segment's element), so omega dt <= sqrt(kappa) on any mesh "
      "(dimensionless). Larger is stiffer (less penetration, a sharper "
      "contact pulse); 0.5 is the most the explicit step allows with its "
      "CFL factor of at most 1.");
    prm.declare_entry(
      "Self contact",
      "auto",
      Patterns::Selection("auto|always|never"),
      "Whether the surface of a body touches itself: 'auto' once some "
      "element has failed (the pieces of a broken body collide), 'always' "
      "from the start (a body that folds), 'never'.");
    prm.declare_entry(
      "Search skin",
      "0.25",
      Patterns::Double(0),
      "Margin of the contact candidate lists, as a fraction of the mean "
      "segment size (dimensionless): the lists are rebuilt when a surface "
      "point has moved half of it. 0: rebuilt every step.");
    prm.leave_subsection();

    prm.enter_subsection("Debris");
    prm.declare_entry("Surface friction coefficient",
                      "0.5",
                      Patterns::Double(0),
                      "Coulomb friction coefficient between debris particles "
                      "and the surfaces of intact bodies (dimensionless).");
    prm.declare_entry(
      "Surface restitution coefficient",
      "0.5",
      Patterns::Double(0, 1),
      "Coefficient of restitution of a particle bouncing off an intact "
      "surface (dimensionless; 1: elastic), from a viscous damping of the "
      "normal penalty spring.");
    prm.leave_subsection();
  }

  void
  SurfaceContact::parse_parameters(ParameterHandler    &prm,
                                   const ParameterFile &file)
  {
    prm.enter_subsection("Contact");
    body_law.friction = prm.get_double("Friction coefficient");
    body_law.damping_ratio
      = restitution_damping_ratio(prm.get_double("Restitution coefficient"));
    penalty_factor = prm.get_double("Penalty factor");
    if (!(penalty_factor > 0))
      file.error({"Contact"}, "Penalty factor", "must be positive");
    const std::string self = prm.get("Self contact");
    self_contact           = self == "auto"     ? SelfContact::automatic
                             : self == "always" ? SelfContact::always
                                                : SelfContact::never;
    skin_factor            = prm.get_double("Search skin");
    prm.leave_subsection();

    prm.enter_subsection("Debris");
    debris_law.friction      = prm.get_double("Surface friction coefficient");
    debris_law.damping_ratio = restitution_damping_ratio(
      prm.get_double("Surface restitution coefficient"));
    prm.leave_subsection();
  }

  bool
  SurfaceContact::bodies_can_touch(const unsigned int bodies) const
  {
    return bodies > 1 || self_contact == SelfContact::always;
  }

  bool
  SurfaceContact::nodes_are_slaves(const BoundarySurface &surface) const
  {
    return n_bodies > 1 || self_contact_on(surface);
  }

  bool
  SurfaceContact::self_contact_on(const BoundarySurface &surface) const
  {
    return self_contact == SelfContact::always
           || (self_contact == SelfContact::automatic && surface.opened());
  }

  void
  SurfaceContact::initialize(const SolidModel &solid, const unsigned int bodies)
  {
    n_bodies = bodies;
    rank     = Utilities::MPI::this_mpi_process(solid.communicator);
    n_ranks  = Utilities::MPI::n_mpi_processes(solid.communicator);
    // dt_e = (smallest altitude) / c = 3 V / (largest face area) / c.
    element_step.resize(solid.n_elements());
    const double *x = solid.reference_position.data();
    for (unsigned int e = 0; e < solid.n_elements(); ++e)
    {
      const auto &c       = solid.connectivity[e];
      double      largest = 0;
      for (unsigned int k = 0; k < 4; ++k)
      {
        double u[3], w[3], n[3];
        largest = std::max(largest,
                           0.5
                             * unit_normal(x + 3 * c[(k + 1) % 4],
                                           x + 3 * c[(k + 2) % 4],
                                           x + 3 * c[(k + 3) % 4],
                                           u,
                                           w,
                                           n));
      }
      const double speed
        = solid.materials[solid.element_body[e]]->reference_step_speed();
      element_step[e] = 3 * solid.reference_volume[e] / largest / speed;
    }
    node_key.assign(solid.n_owned_nodes(), no_segment);
    node_offset.assign(solid.n_owned_nodes(), 0.0);
    node_gap.assign(solid.n_owned_nodes(), 0.0);
  }

  const double *
  SurfaceContact::slave_position(const ParticleCloud *cloud,
                                 const std::size_t    i) const
  {
    return i < nodes.size() ? nodes[i].x
                            : cloud->position.data() + 3 * (i - nodes.size());
  }

  void
  SurfaceContact::gather_node_slaves(const SolidModel &solid)
  {
    std::vector<NodeSlave> local(solid.surface_nodes.size());
    parallel::apply_to_subranges(
      std::size_t(0),
      local.size(),
      [&](const std::size_t begin, const std::size_t end)
      {
        for (std::size_t k = begin; k < end; ++k)
        {
          const unsigned int n = solid.surface_nodes[k];
          NodeSlave         &s = local[k];
          s.global             = solid.global_node_index(n);
          s.key                = node_key[n];
          s.offset             = node_offset[n];
          s.gap                = node_gap[n];
          for (unsigned int d = 0; d < 3; ++d)
          {
            s.x[d] = solid.position.local_element(3 * n + d);
            s.v[d] = solid.velocity.local_element(3 * n + d);
          }
          s.mass  = solid.mass.local_element(3 * n);
          s.body  = solid.node_body[n];
          s.rank  = rank;
          s.local = n;
        }
      },
      std::size_t(2048));
    nodes = n_ranks == 1 ? std::move(local)
                         : all_gather_records(solid.communicator, local);
  }

  bool
  SurfaceContact::search_is_stale(const BoundarySurface &surface,
                                  const ParticleCloud   *cloud,
                                  const bool             with_nodes) const
  {
    if (!built || built_nodes != with_nodes
        || built_surface != surface.revision()
        || built_cloud != (cloud ? cloud->revision : 0)
        || built_n_nodes != nodes.size())
      return true;
    // Every rank sees the same slaves: the same answer on every rank.
    const std::size_t   n = built_position.size() / 3;
    std::vector<double> largest
      = in_order<double>(n,
                         [&](const std::size_t    begin,
                             const std::size_t    end,
                             std::vector<double> &out)
                         {
                           double l = 0;
                           for (std::size_t i = begin; i < end; ++i)
                           {
                             const double *p  = slave_position(cloud, i);
                             double        d2 = 0;
                             for (unsigned int d = 0; d < 3; ++d)
                               d2 += std::pow(p[d] - built_position[3 * i + d],
                                              2);
                             l = std::max(l, d2);
                           }
                           out.push_back(l);
                         });
    const double moved2 = largest.empty()
                            ? 0.0
                            : *std::max_element(largest.begin(), largest.end());
    return std::sqrt(moved2) > 0.5 * skin;
  }

  void
  SurfaceContact::build_candidates(const SolidModel      &solid,
                                   const BoundarySurface &surface,
                                   const ParticleCloud   *cloud,
                                   const bool             with_nodes)
  {
    ++searches;
    const auto         &segments = surface.segments();
    const double *const x        = solid.position.begin();
    const std::size_t   n_nodes  = nodes.size();
    const std::size_t   n_slaves = n_nodes + (cloud ? cloud->size() : 0);
    const bool          self     = self_contact_on(surface);

    // The slave nodes' normals: the area-weighted mean of the normals of
    // their segments on every rank.
    std::vector<double> node_normal;
    if (with_nodes)
    {
      SolidModel::Vector sum;
      sum.reinit(solid.mass);
      for (std::size_t s = 0; s < segments.size(); ++s)
        for (const unsigned int n : segments[s].nodes)
          for (unsigned int d = 0; d < 3; ++d)
            sum.local_element(3 * n + d) += planes[s].normal[d];
      sum.compress(VectorOperation::add);
      std::vector<double> mine(3 * solid.surface_nodes.size());
      for (std::size_t k = 0; k < solid.surface_nodes.size(); ++k)
      {
        const unsigned int n      = solid.surface_nodes[k];
        double             length = 0;
        for (unsigned int d = 0; d < 3; ++d)
          length += std::pow(sum.local_element(3 * n + d), 2);
        length = std::sqrt(length);
        for (unsigned int d = 0; d < 3; ++d)
          mine[3 * k + d]
            = length > 0 ? sum.local_element(3 * n + d) / length : 0;
      }
      node_normal = n_ranks == 1 ? std::move(mine)
                                 : all_gather_records(solid.communicator, mine);
    }

    // Segments: centre, size R (largest distance to a vertex: the depth
    // limit) and unit normal. A slave can touch a segment within this
    // build's life if it is within sqrt(2) R + skin of its centre.
    const std::size_t   n_segments = segments.size();
    std::vector<double> centre(3 * n_segments);
    segment_reach.assign(n_segments, 0.0);
    double size_sum = 0;
    for (std::size_t s = 0; s < n_segments; ++s)
    {
      const auto &sg = segments[s];
      double     *c  = &centre[3 * s];
      for (const unsigned int node : sg.nodes)
        for (unsigned int d = 0; d < 3; ++d)
          c[d] += x[3 * node + d] / 3;
      for (const unsigned int node : sg.nodes)
      {
        double r2 = 0;
        for (unsigned int d = 0; d < 3; ++d)
          r2 += std::pow(x[3 * node + d] - c[d], 2);
        segment_reach[s] = std::max(segment_reach[s], std::sqrt(r2));
      }
      size_sum += segment_reach[s];
      planes[s].reach = segment_reach[s];
    }
    const double total_segments
      = Utilities::MPI::sum(double(n_segments), solid.communicator);
    const double mean_size
      = total_segments > 0
          ? Utilities::MPI::sum(size_sum, solid.communicator) / total_segments
          : 0;
    skin = skin_factor * mean_size;

    built         = true;
    built_nodes   = with_nodes;
    built_surface = surface.revision();
    built_cloud   = cloud ? cloud->revision : 0;
    built_n_nodes = n_nodes;
    built_position.resize(3 * n_slaves);
    for (std::size_t i = 0; i < n_slaves; ++i)
      std::copy_n(slave_position(cloud, i), 3, &built_position[3 * i]);
    candidate_start.assign(n_slaves + 1, 0);
    candidates.clear();
    if (n_segments == 0 || n_slaves == 0)
      return;

    // Bucket sort: each segment goes into every cell its search sphere's
    // box overlaps, so a slave looks only at its own cell.
    std::vector<double> search(n_segments);
    double              lower[3], upper[3], mean_search = 0;
    for (unsigned int d = 0; d < 3; ++d)
    {
      lower[d] = std::numeric_limits<double>::max();
      upper[d] = -lower[d];
    }
    for (std::size_t s = 0; s < n_segments; ++s)
    {
      search[s] = std::sqrt(2.0) * segment_reach[s] + skin;
      mean_search += search[s] / n_segments;
      for (unsigned int d = 0; d < 3; ++d)
      {
        lower[d] = std::min(lower[d], centre[3 * s + d] - search[s]);
        upper[d] = std::max(upper[d], centre[3 * s + d] + search[s]);
      }
    }
    double width = 2 * mean_search, cells = 1;
    for (unsigned int d = 0; d < 3; ++d)
      cells *= (upper[d] - lower[d]) / width + 1;
    // Sparse scenes (bodies far apart) would make most cells empty.
    if (cells > 8.0 * n_segments + 64)
      width *= std::cbrt(cells / (8.0 * n_segments + 64));
    std::size_t dims[3];
    for (unsigned int d = 0; d < 3; ++d)
      dims[d] = static_cast<std::size_t>((upper[d] - lower[d]) / width) + 1;
    const auto coordinate = [&](const double v, const unsigned int d)
    {
      const double c = std::floor((v - lower[d]) / width);
      return static_cast<std::size_t>(std::clamp(c, 0.0, double(dims[d] - 1)));
    };
    const std::size_t         n_cells = dims[0] * dims[1] * dims[2];
    std::vector<unsigned int> cell_start(n_cells + 1, 0), cell_entries;
    const auto for_cells = [&](const std::size_t s, const auto &f)
    {
      std::size_t from[3], to[3];
      for (unsigned int d = 0; d < 3; ++d)
      {
        from[d] = coordinate(centre[3 * s + d] - search[s], d);
        to[d]   = coordinate(centre[3 * s + d] + search[s], d);
      }
      for (std::size_t k = from[2]; k <= to[2]; ++k)
        for (std::size_t j = from[1]; j <= to[1]; ++j)
          for (std::size_t i = from[0]; i <= to[0]; ++i)
            f(i + dims[0] * (j + dims[1] * k));
    };
    for (std::size_t s = 0; s < n_segments; ++s)
      for_cells(s, [&](const std::size_t c) { ++cell_start[c + 1]; });
    for (std::size_t c = 0; c < n_cells; ++c)
      cell_start[c + 1] += cell_start[c];
    cell_entries.resize(cell_start[n_cells]);
    {
      std::vector<unsigned int> fill(cell_start.begin(), cell_start.end() - 1);
      for (std::size_t s = 0; s < n_segments; ++s)
        for_cells(s, [&](const std::size_t c) { cell_entries[fill[c]++] = s; });
    }

    const auto visit = [&](const std::size_t i, const auto &f)
    {
      const double *p = slave_position(cloud, i);
      for (unsigned int d = 0; d < 3; ++d)
        if (p[d] < lower[d] || p[d] > upper[d])
          return;
      const std::size_t c
        = coordinate(p[0], 0)
          + dims[0] * (coordinate(p[1], 1) + dims[1] * coordinate(p[2], 2));
      const NodeSlave *node = i < n_nodes ? &nodes[i] : nullptr;
      for (unsigned int e = cell_start[c]; e < cell_start[c + 1]; ++e)
      {
        const unsigned int s  = cell_entries[e];
        const auto        &sg = segments[s];
        double             d2 = 0;
        for (unsigned int d = 0; d < 3; ++d)
          d2 += std::pow(p[d] - centre[3 * s + d], 2);
        if (d2 > search[s] * search[s])
          continue;
        // Within reach of the narrow phase, with the skin: at most R deep
        // (or in front), on this step's plane of the segment. A slave beside
        // the triangle by more than a quarter of that cannot be a hit before
        // the next build either, but telling costs a projection on the
        // triangle, several times this test: the narrow phase rejects it on
        // the plane at no cost (the same hits, and most builds in a fracture
        // scene, where every failure rebuilds the lists).
        const SegmentPlane &g   = planes[s];
        const double        gap = g.normal[0] * (p[0] - g.origin[0])
                           + g.normal[1] * (p[1] - g.origin[1])
                           + g.normal[2] * (p[2] - g.origin[2]);
        if (std::abs(gap) > segment_reach[s] + skin)
          continue;
        if (node)
        {
          if (std::find(sg.global_nodes.begin(),
                        sg.global_nodes.end(),
                        node->global)
              != sg.global_nodes.end())
            continue;
          if (!self && solid.element_body[sg.element] == node->body)
            continue;
          // Facing each other, within about 80 degrees of head-on (not
          // merely by round-off, as a face's own neighbours at right
          // angles would be).
          const double *m      = &node_normal[3 * i];
          const double *normal = planes[s].normal;
          if (m[0] * normal[0] + m[1] * normal[1] + m[2] * normal[2] > -0.2)
            continue;
        }
        f(s);
      }
    };
    // One pass: each chunk of slaves lists its candidates in slave order
    // and the chunks join in order (the same lists on any number of
    // threads); counting then gives each slave's start.
    struct Entry
    {
      unsigned int slave, segment;
    };
    const std::vector<Entry> found = in_order<Entry>(
      n_slaves,
      [&](const std::size_t   begin,
          const std::size_t   end,
          std::vector<Entry> &out)
      {
        for (std::size_t i = begin; i < end; ++i)
          visit(i,
                [&](const unsigned int s) {
                  out.push_back({static_cast<unsigned int>(i), s});
                });
      });
    for (const Entry &e : found)
      ++candidate_start[e.slave + 1];
    for (std::size_t i = 0; i < n_slaves; ++i)
      candidate_start[i + 1] += candidate_start[i];
    candidates.resize(found.size());
    for (std::size_t k = 0; k < found.size(); ++k)
      candidates[k] = found[k].segment;
  }

  void
  SurfaceContact::update_frames(const SolidModel      &solid,
                                const BoundarySurface &surface)
  {
    const auto         &segments = surface.segments();
    const double *const x        = solid.position.begin();
    planes.resize(segments.size());
    duals.resize(segments.size());
    parallel::apply_to_subranges(
      std::size_t(0),
      segments.size(),
      [&](const std::size_t begin, const std::size_t end)
      {
        for (std::size_t s = begin; s < end; ++s)
        {
          const auto   &sg = segments[s];
          SegmentPlane &g  = planes[s];
          SegmentDual  &h  = duals[s];
          const double *a  = x + 3 * sg.nodes[0];
          std::copy_n(a, 3, g.origin);
          double       u[3], w[3];
          const double twice_area = unit_normal(
            a, x + 3 * sg.nodes[1], x + 3 * sg.nodes[2], u, w, g.normal);
          const double scale = twice_area > 0 ? 1 / twice_area : 0;
          // Set by the list build (a new segment has none until then).
          g.reach = s < segment_reach.size() ? segment_reach[s] : 0;
          // w_b = (q x w) . n / 2A = q . (w x n) / 2A, w_c = q . (n x u) / 2A.
          cross(w, g.normal, h.b);
          cross(g.normal, u, h.c);
          for (unsigned int d = 0; d < 3; ++d)
          {
            h.b[d] *= scale;
            h.c[d] *= scale;
          }
        }
      },
      std::size_t(1024));
  }

  std::vector<SurfaceContact::Hit>
  SurfaceContact::find_hits(const SolidModel      &solid,
                            const BoundarySurface &surface,
                            const ParticleCloud   *cloud,
                            const double           previous_step) const
  {
    const auto         &segments = surface.segments();
    const double *const x        = solid.position.begin();
    const double *const v        = solid.velocity.begin();
    const double *const m        = solid.mass.begin();
    const std::size_t   n_slaves = candidate_start.size() - 1;
    return in_order<Hit>(
      n_slaves,
      [&](const std::size_t begin, const std::size_t end, std::vector<Hit> &out)
      {
        for (std::size_t i = begin; i < end; ++i)
        {
          if (candidate_start[i] == candidate_start[i + 1])
            continue;
          const double *p = slave_position(cloud, i);
          Hit           best;
          best.distance2      = std::numeric_limits<double>::max();
          best.key            = no_segment;
          const auto consider = [&](const unsigned int s, const Projection &h)
          {
            const double distance2  = h.gap * h.gap + h.lateral * h.lateral;
            const std::uint64_t key = segments[s].key;
            if (distance2 > best.distance2
                || (distance2 == best.distance2 && key > best.key))
              return;
            best.distance2 = distance2;
            best.segment   = s;
            best.key       = key;
            best.gap       = h.gap;
            std::copy_n(h.weights, 3, best.weights);
            std::copy_n(h.normal, 3, best.normal);
          };
          // Behind the plane, not deeper than the segment's size, and over
          // the triangle; failing that, beside it by at most a quarter of
          // the depth: where a slightly bent surface leaves gaps between
          // the triangles' prisms (the dead zones of node-to-segment
          // contact) and at the edge of a face. Most candidates fail the
          // first tests, on the plane alone.
          bool beside_pending = false;
          for (unsigned int k = candidate_start[i]; k < candidate_start[i + 1];
               ++k)
          {
            const unsigned int  s = candidates[k];
            const SegmentPlane &g = planes[s];
            const double        q[3]
              = {p[0] - g.origin[0], p[1] - g.origin[1], p[2] - g.origin[2]};
            const double gap
              = g.normal[0] * q[0] + g.normal[1] * q[1] + g.normal[2] * q[2];
            if (!(gap < 0) || gap < -g.reach)
              continue;
            const SegmentDual &dual = duals[s];
            const double       wb
              = dual.b[0] * q[0] + dual.b[1] * q[1] + dual.b[2] * q[2];
            const double wc
              = dual.c[0] * q[0] + dual.c[1] * q[1] + dual.c[2] * q[2];
            const double w[3] = {1 - wb - wc, wb, wc};
            // On an edge or a vertex up to rounding (meshes that match
            // across the contact put every slave there) is inside.
            constexpr double rounding = -1e-12;
            if (w[0] >= rounding && w[1] >= rounding && w[2] >= rounding)
            {
              Projection h;
              h.gap     = gap;
              h.lateral = 0;
              for (unsigned int a = 0; a < 3; ++a)
                h.weights[a] = std::max(w[a], 0.0);
              const double sum = h.weights[0] + h.weights[1] + h.weights[2];
              for (double &weight : h.weights)
                weight /= sum;
              std::copy_n(g.normal, 3, h.normal);
              consider(s, h);
            }
            else
              beside_pending = true;
          }
          if (best.key == no_segment && beside_pending)
            for (unsigned int k = candidate_start[i];
                 k < candidate_start[i + 1];
                 ++k)
            {
              const unsigned int s  = candidates[k];
              const auto        &sg = segments[s];
              Projection         h;
              if (project(p,
                          x + 3 * sg.nodes[0],
                          x + 3 * sg.nodes[1],
                          x + 3 * sg.nodes[2],
                          h)
                  && h.gap < 0 && h.gap >= -segment_reach[s]
                  && h.lateral <= -0.25 * h.gap)
                consider(s, h);
            }
          if (best.key == no_segment)
            continue;
          best.slave              = i;
          best.rank               = rank;
          const auto   &sg        = segments[best.segment];
          const double *vs        = i < nodes.size() ? nodes[i].v
                                                     : cloud->velocity.data()
                                                  + 3 * (i - nodes.size());
          best.point_inverse_mass = 0;
          for (unsigned int d = 0; d < 3; ++d)
            best.point_velocity[d] = 0;
          for (unsigned int a = 0; a < 3; ++a)
          {
            const unsigned int n = sg.nodes[a];
            best.point_inverse_mass
              += best.weights[a] * best.weights[a] / m[3 * n];
            for (unsigned int d = 0; d < 3; ++d)
              best.point_velocity[d] += best.weights[a] * v[3 * n + d];
          }
          best.element_step = element_step[sg.element];
          best.previous_gap = 0;
          out.push_back(best);
          // Where the slave was against this plane at the previous step
          // (positions x - dt v), for a new contact only.
          const std::uint64_t last_key
            = i < nodes.size() ? nodes[i].key
                               : cloud->surface_key[i - nodes.size()];
          if (last_key == best.key)
            continue;
          double previous[4][3];
          for (unsigned int d = 0; d < 3; ++d)
          {
            previous[3][d] = p[d] - previous_step * vs[d];
            for (unsigned int a = 0; a < 3; ++a)
              previous[a][d] = x[3 * sg.nodes[a] + d]
                               - previous_step * v[3 * sg.nodes[a] + d];
          }
          Projection before;
          out.back().previous_gap = project(previous[3],
                                            previous[0],
                                            previous[1],
                                            previous[2],
                                            before)
                                      ? before.gap
                                      : 0.0;
        }
      });
  }

  void
  SurfaceContact::add_forces(SolidModel            &solid,
                             const BoundarySurface &surface,
                             ParticleCloud         *cloud,
                             const double           previous_step,
                             const double           dt)
  {
    mine.spring_energy            = 0;
    mine.max_penetration          = 0;
    mine.normal_force             = 0;
    const bool        with_nodes  = nodes_are_slaves(surface);
    const std::size_t n_particles = cloud ? cloud->size() : 0;
    if (!with_nodes && n_particles == 0)
    {
      // The search is skipped entirely: one body that cannot touch
      // itself, no debris.
      nodes.clear();
      built = false;
      return;
    }
    if (with_nodes)
      gather_node_slaves(solid);
    else
      nodes.clear();
    // The segments' planes serve the list build (normals) and the narrow
    // phase.
    const bool stale = search_is_stale(surface, cloud, with_nodes);
    if (stale || !candidates.empty())
      update_frames(solid, surface);
    if (stale)
      build_candidates(solid, surface, cloud, with_nodes);
    std::vector<Hit> hits = find_hits(solid, surface, cloud, previous_step);
    if (n_ranks > 1)
    {
      // Every rank sees every hit and keeps, per slave, the nearest one
      // (ties: the smaller key): the same choice everywhere.
      hits = all_gather_records(solid.communicator, hits);
      std::stable_sort(hits.begin(),
                       hits.end(),
                       [](const Hit &a, const Hit &b)
                       {
                         if (a.slave != b.slave)
                           return a.slave < b.slave;
                         if (a.distance2 != b.distance2)
                           return a.distance2 < b.distance2;
                         return a.key < b.key;
                       });
      hits.erase(std::unique(hits.begin(),
                             hits.end(),
                             [](const Hit &a, const Hit &b)
                             { return a.slave == b.slave; }),
                 hits.end());
    }

    const auto        &segments     = surface.segments();
    const bool         parallel_run = n_ranks > 1;
    SolidModel::Vector reactions;
    if (parallel_run)
      reactions.reinit(solid.force);
    double *const f = parallel_run ? reactions.begin() : solid.force.begin();

    for (const unsigned int n : solid.surface_nodes)
    {
      node_key[n]    = no_segment;
      node_offset[n] = 0;
      node_gap[n]    = 0;
    }
    std::vector<std::uint64_t> particle_key(n_particles, no_segment);
    std::vector<double>        particle_offset(n_particles, 0.0),
      particle_gap(n_particles, 0.0);

    for (const Hit &h : hits)
    {
      const bool        is_node = h.slave < nodes.size();
      const std::size_t j       = h.slave - nodes.size();
      const double      mass = is_node ? nodes[h.slave].mass : cloud->mass[j];
      const double *vs = is_node ? nodes[h.slave].v : &cloud->velocity[3 * j];
      const std::uint64_t old_key
        = is_node ? nodes[h.slave].key : cloud->surface_key[j];
      const double old_offset
        = is_node ? nodes[h.slave].offset : cloud->surface_offset[j];
      const double old_gap
        = is_node ? nodes[h.slave].gap : cloud->surface_gap[j];
      const Law &law = is_node ? body_law : debris_law;

      // The same segment: the ignored depth follows the slave out. A new
      // one: the penalty's gap goes on from the last step's (0 if none)
      // by the slave's motion relative to the new plane, so a slave that
      // was already behind it (it was there before the segment was, or it
      // passes from one segment to another) gets no kick.
      const double offset
        = old_key == h.key
            ? std::min(0.0, std::max(old_offset, h.gap))
            : std::min(0.0,
                       h.previous_gap
                         - (old_key == no_segment ? 0.0 : old_gap));
      const double gap = h.gap - offset;
      if (is_node)
      {
        if (nodes[h.slave].rank == rank)
        {
          node_key[nodes[h.slave].local]    = h.key;
          node_offset[nodes[h.slave].local] = offset;
          node_gap[nodes[h.slave].local]    = std::min(gap, 0.0);
        }
      }
      else
      {
        particle_key[j]    = h.key;
        particle_offset[j] = offset;
        particle_gap[j]    = std::min(gap, 0.0);
      }
      if (gap >= 0)
        continue;

      const double mu = 1 / (1 / mass + h.point_inverse_mass);
      const double k  = penalty_factor * mu / (h.element_step * h.element_step);
      double       v_rel[3], vn = 0;
      for (unsigned int d = 0; d < 3; ++d)
      {
        v_rel[d] = vs[d] - h.point_velocity[d];
        vn += v_rel[d] * h.normal[d];
      }
      // The dashpot may pull while the slave is inside (the exact
      // restitution of a spring-dashpot; see Ground).
      const double fn
        = -k * gap - 2 * law.damping_ratio * std::sqrt(k * mu) * vn;
      double ft[3], t2 = 0;
      for (unsigned int d = 0; d < 3; ++d)
      {
        ft[d] = -mu * (v_rel[d] - vn * h.normal[d]) / dt;
        t2 += ft[d] * ft[d];
      }
      const double limit = law.friction * std::max(fn, 0.0);
      if (t2 > limit * limit)
        for (double &c : ft)
          c *= limit / std::sqrt(t2);
      double force[3], work = 0;
      for (unsigned int d = 0; d < 3; ++d)
        force[d] = fn * h.normal[d] + ft[d];
      // The work of friction and damping (the force beyond the spring's)
      // over the step, at the mean of the relative velocity before and
      // after it, as this force alone changes it: the leapfrog's own
      // measure of work, exact where the force stops the sliding in one
      // step.
      for (unsigned int d = 0; d < 3; ++d)
        work += (force[d] + k * gap * h.normal[d])
                * (v_rel[d] + 0.5 * dt * force[d] / mu) * dt;

      if (is_node)
      {
        if (nodes[h.slave].rank == rank)
          for (unsigned int d = 0; d < 3; ++d)
            solid.force.local_element(3 * nodes[h.slave].local + d) += force[d];
      }
      else
        for (unsigned int d = 0; d < 3; ++d)
          cloud->force[3 * j + d] += force[d];
      if (h.rank != rank)
        continue;
      const auto &sg = segments[h.segment];
      for (unsigned int a = 0; a < 3; ++a)
        for (unsigned int d = 0; d < 3; ++d)
          f[3 * sg.nodes[a] + d] -= h.weights[a] * force[d];
      mine.spring_energy += 0.5 * k * gap * gap;
      mine.dissipated += work;
      mine.max_penetration = std::max(mine.max_penetration, -gap);
      if (is_node)
        mine.normal_force += fn;
    }
    if (cloud)
    {
      cloud->surface_key    = std::move(particle_key);
      cloud->surface_offset = std::move(particle_offset);
      cloud->surface_gap    = std::move(particle_gap);
    }
    if (parallel_run)
    {
      reactions.compress(VectorOperation::add);
      for (unsigned int i = 0; i < 3 * solid.n_owned_nodes(); ++i)
        solid.force.local_element(i) += reactions.local_element(i);
    }
  }

  SurfaceContact::Report
  SurfaceContact::report(const MPI_Comm communicator) const
  {
    Report r;
    r.spring_energy   = Utilities::MPI::sum(mine.spring_energy, communicator);
    r.dissipated      = Utilities::MPI::sum(mine.dissipated, communicator);
    r.max_penetration = Utilities::MPI::max(mine.max_penetration, communicator);
    r.normal_force    = Utilities::MPI::sum(mine.normal_force, communicator);
    return r;
  }

  void
  SurfaceContact::save(CheckpointWriter &out) const
  {
    out.put("contact/node_key", node_key);
    out.put("contact/node_offset", node_offset);
    out.put("contact/node_gap", node_gap);
    out.put("contact/report", mine);
    out.put("contact/searches", searches);
  }

  void
  SurfaceContact::load(CheckpointReader &in)
  {
    in.get("contact/node_key", node_key);
    in.get("contact/node_offset", node_offset);
    in.get("contact/node_gap", node_gap);
    in.get("contact/report", mine);
    in.get("contact/searches", searches);
    // The candidate lists are built again at the next step: they hold
    // every segment within reach, so the contacts found are the same.
    built = false;
  }
} // namespace hyfrac
