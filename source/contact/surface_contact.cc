#include <algorithm>
#include <cmath>
#include <deal.II/base/mpi.h>
#include <deal.II/base/parallel.h>
#include <hyfrac/base/all_gather.h>
#include <hyfrac/contact/ground.h>
#include <hyfrac/contact/surface_contact.h>
#include <hyfrac/fracture/boundary_surface.h>
#include <hyfrac/particles/particle_cloud.h>
#include <hyfrac/solid/solid_model.h>

namespace hyfrac
{
  using namespace dealii;

  void
  SurfaceContact::declare_parameters(ParameterHandler &prm)
  {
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
  SurfaceContact::parse_parameters(ParameterHandler &prm, const ParameterFile &)
  {
    prm.enter_subsection("Debris");
    friction    = prm.get_double("Surface friction coefficient");
    restitution = prm.get_double("Surface restitution coefficient");
    prm.leave_subsection();
  }


  void
  SurfaceContact::add_forces(SolidModel            &solid,
                             const BoundarySurface &surface,
                             ParticleCloud         &cloud,
                             const double           penalty_factor,
                             const double           first_step,
                             const double           dt)
  {
    spring_energy       = 0;
    max_penetration     = 0;
    const std::size_t n = cloud.size();
    if (n == 0 || first_step == 0)
      return;
    const auto         &segments = surface.segments();
    const double *const x        = solid.position.begin();
    const double *const v        = solid.velocity.begin();
    const double *const m        = solid.mass.begin();
    const double       *xp       = cloud.position.data();

    // The segments near the particles.
    double lower[3], upper[3];
    for (unsigned int d = 0; d < 3; ++d)
      lower[d] = upper[d] = xp[d];
    for (std::size_t i = 0; i < n; ++i)
      for (unsigned int d = 0; d < 3; ++d)
      {
        lower[d] = std::min(lower[d], xp[3 * i + d]);
        upper[d] = std::max(upper[d], xp[3 * i + d]);
      }
    // Centre and size (largest distance from the centre to a vertex) of
    // every segment; the search keeps those within reach of the particles.
    std::vector<double> centre(3 * segments.size()), size(segments.size());
    double              largest = 0;
    for (unsigned int s = 0; s < segments.size(); ++s)
    {
      double *c = &centre[3 * s];
      for (const unsigned int node : segments[s].nodes)
        for (unsigned int d = 0; d < 3; ++d)
          c[d] += x[3 * node + d] / 3;
      for (const unsigned int node : segments[s].nodes)
      {
        double r2 = 0;
        for (unsigned int d = 0; d < 3; ++d)
          r2 += std::pow(x[3 * node + d] - c[d], 2);
        size[s] = std::max(size[s], std::sqrt(r2));
      }
      largest = std::max(largest, size[s]);
    }
    std::vector<unsigned int> near;
    for (unsigned int s = 0; s < segments.size(); ++s)
    {
      bool inside = true;
      for (unsigned int d = 0; d < 3; ++d)
        inside = inside && centre[3 * s + d] >= lower[d] - 2 * largest
                 && centre[3 * s + d] <= upper[d] + 2 * largest;
      if (inside)
        near.push_back(s);
    }

    std::vector<Contact> found;
    if (near.empty())
    {
      std::fill(cloud.surface_key.begin(),
                cloud.surface_key.end(),
                ParticleCloud::no_surface);
      std::fill(cloud.surface_offset.begin(), cloud.surface_offset.end(), 0.0);
    }
    else
    {
      // A grid of cells twice the largest segment wide over the box: a
      // particle within a segment's size of its plane is at most two sizes
      // from its centre, one cell.
      double width = 2 * largest;
      double cells = 1;
      for (unsigned int d = 0; d < 3; ++d)
      {
        lower[d] -= 2 * largest;
        upper[d] += 2 * largest;
        cells *= (upper[d] - lower[d]) / width + 1;
      }
      if (cells > 2.0 * near.size() + 64)
        width *= std::cbrt(cells / (2.0 * near.size() + 64));
      unsigned int dims[3];
      for (unsigned int d = 0; d < 3; ++d)
        dims[d] = static_cast<unsigned int>((upper[d] - lower[d]) / width) + 1;
      const auto coordinate = [&](const double *p, const unsigned int d)
      {
        const double c = std::floor((p[d] - lower[d]) / width);
        return static_cast<int>(std::clamp(c, 0.0, double(dims[d] - 1)));
      };
      const auto cell_of = [&](const int cx, const int cy, const int cz)
      { return cx + dims[0] * (cy + std::size_t(dims[1]) * cz); };
      const std::size_t n_cells = std::size_t(dims[0]) * dims[1] * dims[2];
      cell_start.assign(n_cells + 1, 0);
      std::vector<std::size_t> cell(near.size());
      for (unsigned int k = 0; k < near.size(); ++k)
      {
        const double *c = &centre[3 * near[k]];
        cell[k] = cell_of(coordinate(c, 0), coordinate(c, 1), coordinate(c, 2));
        ++cell_start[cell[k] + 1];
      }
      for (std::size_t c = 0; c < n_cells; ++c)
        cell_start[c + 1] += cell_start[c];
      cell_entries.resize(near.size());
      {
        std::vector<unsigned int> fill(cell_start.begin(),
                                       cell_start.end() - 1);
        for (unsigned int k = 0; k < near.size(); ++k)
          cell_entries[fill[cell[k]]++] = k;
      }

      // Narrow phase, per particle in parallel: the segment it is least
      // deep behind.
      std::vector<Contact> best(n);
      parallel::apply_to_subranges(
        std::size_t(0),
        n,
        [&](const std::size_t begin, const std::size_t end)
        {
          for (std::size_t i = begin; i < end; ++i)
          {
            Contact &b       = best[i];
            b.segment        = numbers::invalid_unsigned_int;
            b.gap            = -std::numeric_limits<double>::max();
            const double *p  = xp + 3 * i;
            const int     c0 = coordinate(p, 0), c1 = coordinate(p, 1),
                      c2 = coordinate(p, 2);
            for (int dz = -1; dz <= 1; ++dz)
              for (int dy = -1; dy <= 1; ++dy)
                for (int dx = -1; dx <= 1; ++dx)
                {
                  const int cx = c0 + dx, cy = c1 + dy, cz = c2 + dz;
                  if (cx < 0 || cy < 0 || cz < 0 || cx >= int(dims[0])
                      || cy >= int(dims[1]) || cz >= int(dims[2]))
                    continue;
                  const std::size_t c = cell_of(cx, cy, cz);
                  for (unsigned int e = cell_start[c]; e < cell_start[c + 1];
                       ++e)
                  {
                    const unsigned int k  = cell_entries[e];
                    const auto        &sg = segments[near[k]];
                    const double      *a  = x + 3 * sg.nodes[0],
                                 *bb      = x + 3 * sg.nodes[1],
                                 *cc      = x + 3 * sg.nodes[2];
                    double u[3], w[3], q[3];
                    for (unsigned int d = 0; d < 3; ++d)
                    {
                      u[d] = bb[d] - a[d];
                      w[d] = cc[d] - a[d];
                      q[d] = p[d] - a[d];
                    }
                    double       normal[3] = {u[1] * w[2] - u[2] * w[1],
                                              u[2] * w[0] - u[0] * w[2],
                                              u[0] * w[1] - u[1] * w[0]};
                    const double area2
                      = std::sqrt(normal[0] * normal[0] + normal[1] * normal[1]
                                  + normal[2] * normal[2]);
                    if (!(area2 > 0))
                      continue;
                    for (double &c : normal)
                      c /= area2;
                    const double gap
                      = normal[0] * q[0] + normal[1] * q[1] + normal[2] * q[2];
                    if (gap >= 0 || gap < -size[near[k]] || gap <= b.gap)
                      continue;
                    // Barycentric weights of the projection.
                    double proj[3];
                    for (unsigned int d = 0; d < 3; ++d)
                      proj[d] = q[d] - gap * normal[d];
                    const auto twice_area
                      = [&](const double *e1, const double *e2)
                    {
                      return normal[0] * (e1[1] * e2[2] - e1[2] * e2[1])
                             + normal[1] * (e1[2] * e2[0] - e1[0] * e2[2])
                             + normal[2] * (e1[0] * e2[1] - e1[1] * e2[0]);
                    };
                    double to_b[3], to_c[3];
                    for (unsigned int d = 0; d < 3; ++d)
                    {
                      to_b[d] = u[d] - proj[d];
                      to_c[d] = w[d] - proj[d];
                    }
                    const double wa        = twice_area(to_b, to_c) / area2;
                    const double wb        = twice_area(proj, w) / area2;
                    const double wc        = 1 - wa - wb;
                    const double tolerance = -1e-12;
                    if (wa < tolerance || wb < tolerance || wc < tolerance)
                      continue;
                    b.segment    = near[k];
                    b.gap        = gap;
                    b.weights[0] = wa;
                    b.weights[1] = wb;
                    b.weights[2] = wc;
                    for (unsigned int d = 0; d < 3; ++d)
                      b.force[d] = normal[d]; // the normal, for now
                  }
                }
          }
        },
        std::size_t(256));


      // Forces, in particle order.
      const double scale = penalty_factor / (first_step * first_step);
      const double zeta  = restitution_damping_ratio(restitution);
      for (std::size_t i = 0; i < n; ++i)
      {
        Contact c = best[i];
        if (c.segment == numbers::invalid_unsigned_int)
        {
          cloud.surface_key[i]    = ParticleCloud::no_surface;
          cloud.surface_offset[i] = 0;
          continue;
        }
        c.particle             = i;
        const auto  &sg        = segments[c.segment];
        const double normal[3] = {c.force[0], c.force[1], c.force[2]};
        // The contact point moves by sum_a w_a^2 F / m_a when the nodes
        // take w_a F: its mass is 1 / sum_a (w_a^2 / m_a), and the pair's
        // reduced mass mu sets the stiffness, the damping and the force
        // that stops their relative sliding in one step.
        double inverse_mu = 1 / cloud.mass[i], v_rel[3];
        for (unsigned int d = 0; d < 3; ++d)
          v_rel[d] = cloud.velocity[3 * i + d];
        for (unsigned int a = 0; a < 3; ++a)
        {
          inverse_mu += c.weights[a] * c.weights[a] / m[3 * sg.nodes[a]];
          for (unsigned int d = 0; d < 3; ++d)
            v_rel[d] -= c.weights[a] * v[3 * sg.nodes[a] + d];
        }
        const double mu = 1 / inverse_mu;
        // A particle found deep behind a segment it did not touch before
        // got there unseen (past an edge, or the segment is new: its
        // neighbour failed). The penalty counts only the penetration beyond
        // that first depth, which follows the particle out: pushing it out
        // at once would fling it with the spring's energy.
        const std::uint64_t key    = 4 * std::uint64_t(sg.element) + sg.face;
        double             &offset = cloud.surface_offset[i];
        if (cloud.surface_key[i] != key)
          offset = c.gap < -0.1 * size[c.segment] ? c.gap : 0.0;
        else
          offset = std::min(0.0, std::max(offset, c.gap));
        cloud.surface_key[i] = key;
        c.gap -= offset;
        if (c.gap >= 0)
          continue;
        const double k  = scale * mu;
        double       vn = 0;
        for (unsigned int d = 0; d < 3; ++d)
          vn += v_rel[d] * normal[d];
        // The dashpot may pull while the particle is inside (the exact
        // restitution of a spring-dashpot; see Ground).
        const double fn = -k * c.gap - 2 * zeta * std::sqrt(k * mu) * vn;
        double       ft[3], t2 = 0;
        for (unsigned int d = 0; d < 3; ++d)
        {
          ft[d] = -mu * (v_rel[d] - vn * normal[d]) / dt;
          t2 += ft[d] * ft[d];
        }
        const double limit = friction * std::max(fn, 0.0);
        if (t2 > limit * limit)
          for (double &f : ft)
            f *= limit / std::sqrt(t2);
        c.work   = 0;
        c.energy = 0.5 * k * c.gap * c.gap;
        for (unsigned int d = 0; d < 3; ++d)
        {
          const double spring = -k * c.gap * normal[d];
          c.force[d]          = fn * normal[d] + ft[d];
          // Friction and damping work: the force beyond the spring's.
          c.work += (c.force[d] - spring) * v_rel[d] * dt;
        }
        found.push_back(c);
      }
    }

    // Every rank's contacts act on the (replicated) particles, in rank
    // order; the reactions act on this rank's nodes.
    const std::vector<Contact> all
      = Utilities::MPI::n_mpi_processes(solid.communicator) == 1
          ? found
          : all_gather_records(solid.communicator, found);
    for (const Contact &c : all)
      for (unsigned int d = 0; d < 3; ++d)
        cloud.force[3 * c.particle + d] += c.force[d];
    const bool parallel_run
      = Utilities::MPI::n_mpi_processes(solid.communicator) > 1;
    SolidModel::Vector reactions;
    if (parallel_run)
      reactions.reinit(solid.force);
    double *const f = parallel_run ? reactions.begin() : solid.force.begin();
    for (const Contact &c : found)
    {
      const auto &sg = segments[c.segment];
      for (unsigned int a = 0; a < 3; ++a)
        for (unsigned int d = 0; d < 3; ++d)
          f[3 * sg.nodes[a] + d] -= c.weights[a] * c.force[d];
      spring_energy += c.energy;
      dissipated += c.work;
      max_penetration = std::max(max_penetration, -c.gap);
    }
    if (parallel_run)
    {
      reactions.compress(VectorOperation::add);
      for (unsigned int i = 0; i < 3 * solid.n_owned_nodes(); ++i)
        solid.force.local_element(i) += reactions.local_element(i);
    }
  }
} // namespace hyfrac
