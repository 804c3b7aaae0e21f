#include <algorithm>
#include <cmath>
#include <deal.II/base/mpi.h>
#include <deal.II/base/parallel.h>
#include <hyfrac/base/all_gather.h>
#include <hyfrac/base/checkpoint_archive.h>
#include <hyfrac/base/lanes.h>
#include <hyfrac/base/parallel_chunks.h>
#include <hyfrac/contact/boundary_surface.h>
#include <hyfrac/contact/ground.h>
#include <hyfrac/contact/segment_grid.h>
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

    /// How far ahead the narrow phase asks for the memory it reads through
    /// indices, which no hardware prefetcher can follow: the listed frames
    /// of the slave this many slaves on, and the node positions and the
    /// frames' lines of the segment blocks this many blocks on. The lines
    /// are in cache when their turn comes, the element kernel's sweep
    /// having evicted them since the last step. Eight, measured on the
    /// debris-cloud benchmark against 1, 2, 4 and 16 (doc/performance.md,
    /// session 24).
    constexpr unsigned int slaves_ahead = 8;
    constexpr unsigned int blocks_ahead = 8;
  } // namespace

  using namespace chunks;
  using namespace segment_geometry;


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
      "Passes",
      "two",
      Patterns::Selection("two|one"),
      "Which surface nodes are slaves between two bodies. 'two': all of "
      "them, each against the other body's segments (the symmetric "
      "treatment: neither surface passes through the other). 'one': of two "
      "bodies, only the nodes of the one named first in Bodies/Names, "
      "against the other's segments: half the search and force work at "
      "each interface, but the other body's nodes may pass through the "
      "slave body's faces between its nodes. Suits interfaces of matching "
      "meshes; name first the body whose nodes touch first (a coarse ball "
      "on a finer plate: the ball). The pieces of one body, and the debris "
      "particles, are slaves either way.");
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
    one_pass               = prm.get("Passes") == "one";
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
    element_rate.resize(solid.n_elements());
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
      element_rate[e] = largest * speed / (3 * solid.reference_volume[e]);
    }
    static_assert(ContactState{}.key == no_segment,
                  "a node without contact has no segment");
    node_state.assign(solid.n_owned_nodes(), ContactState{});
    contact_step = 0;

    // Which body's nodes are the slaves of which body's segments: all of
    // them with two passes; with one, those of the body named first of a
    // pair.
    slave_side.assign(n_bodies * n_bodies, 1);
    if (one_pass)
      for (unsigned int p = 0; p < n_bodies; ++p)
        for (unsigned int q = 0; q < p; ++q)
          slave_side[p * n_bodies + q] = 0;
  }

  SurfaceContact::SlaveView
  SurfaceContact::slave_view(const ParticleCloud *cloud) const
  {
    SlaveView view;
    view.records         = nodes.data();
    view.n_nodes         = nodes.size();
    view.in_place        = in_place;
    view.recorded        = recorded_surface.data();
    view.node_x          = step_position;
    view.node_v          = step_velocity;
    view.node_m          = step_mass;
    view.states          = node_state.data();
    view.step            = contact_step;
    view.rank            = rank;
    view.particle_x      = cloud ? cloud->position.data() : nullptr;
    view.particle_v      = cloud ? cloud->velocity.data() : nullptr;
    view.particle_m      = cloud ? cloud->mass.data() : nullptr;
    view.particle_key    = cloud ? cloud->surface_key.data() : nullptr;
    view.particle_offset = cloud ? cloud->surface_offset.data() : nullptr;
    view.particle_gap    = cloud ? cloud->surface_gap.data() : nullptr;
    return view;
  }

  void
  SurfaceContact::gather_node_slaves(const SolidModel &solid, const bool full)
  {
    const std::size_t         n_own        = solid.surface_nodes.size();
    const MPI_Comm            communicator = solid.communicator;
    std::vector<unsigned int> counts;
    bool                      sparse = false;
    if (n_ranks > 1)
    {
      counts = all_gather_records(communicator,
                                  std::vector<unsigned int>{
                                    static_cast<unsigned int>(n_own)});
      sparse = !full && refresh_valid && counts == gathered_counts;
    }
    // The records are filled in place (on one rank, or between builds in
    // this rank's block), else in a kept buffer for the all-gather: no
    // buffer of the size of the surface is made and freed at every step.
    NodeSlave *out;
    if (n_ranks == 1)
    {
      in_place      = true;
      step_position = solid.position.begin();
      step_velocity = solid.velocity.begin();
      step_mass     = solid.mass.begin();
      nodes_current = true;
      if (nodes.size() == n_own && recorded_surface == solid.surface_nodes)
        return;
      recorded_surface = solid.surface_nodes;
      nodes.resize(n_own);
      out = nodes.data();
    }
    else if (sparse)
      out = nodes.data() + node_begin[rank];
    else
    {
      own_slaves.resize(n_own);
      out = own_slaves.data();
    }
    const SlaveView last_step = slave_view(nullptr);
    parallel::apply_to_subranges(
      std::size_t(0),
      n_own,
      [&](const std::size_t begin, const std::size_t end)
      {
        for (std::size_t k = begin; k < end; ++k)
        {
          const unsigned int n    = solid.surface_nodes[k];
          NodeSlave         &s    = out[k];
          s.global                = solid.global_node_index(n);
          const ContactState last = last_step.last_state_of_local(n);
          s.key                   = last.key;
          s.offset                = last.offset;
          s.gap                   = last.gap;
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
    nodes_current = true;
    if (n_ranks == 1)
      return;
    if (!sparse)
    {
      all_gather_records(communicator, own_slaves, nodes);
      gathered_counts = counts;
      node_begin.assign(1, 0);
      for (const unsigned int n : counts)
        node_begin.push_back(node_begin.back() + n);
      refresh_valid = false;
      return;
    }
    send_slaves.resize(n_ranks);
    for (unsigned int r = 0; r < n_ranks; ++r)
    {
      send_slaves[r].clear();
      for (const unsigned int k : refresh_for[r])
        send_slaves[r].push_back(out[k]);
    }
    std::vector<int>             received;
    const std::vector<NodeSlave> arriving
      = all_to_all_records(communicator, send_slaves, received);
    std::size_t at = 0;
    for (unsigned int r = 0; r < n_ranks; ++r)
      for (int m = 0; m < received[r]; ++m)
        nodes[requested_from[r][m]] = arriving[at++];
    nodes_current = false;
  }

  void
  SurfaceContact::find_refresh_lists(const MPI_Comm communicator)
  {
    std::vector<std::vector<unsigned int>> requests(n_ranks);
    requested_from.assign(n_ranks, {});
    for (std::size_t i = 0; i < nodes.size(); ++i)
    {
      const unsigned int owner = nodes[i].rank;
      if (owner != rank && candidate_start[i] != candidate_start[i + 1])
      {
        requested_from[owner].push_back(i);
        requests[owner].push_back(i - node_begin[owner]);
      }
    }
    std::vector<int>                received;
    const std::vector<unsigned int> asked
      = all_to_all_records(communicator, requests, received);
    refresh_for.assign(n_ranks, {});
    std::size_t at = 0;
    for (unsigned int r = 0; r < n_ranks; ++r)
    {
      refresh_for[r].assign(asked.begin() + at,
                            asked.begin() + at + received[r]);
      at += received[r];
    }
    refresh_valid = true;
  }

  void
  SurfaceContact::gather_particle_slaves(const MPI_Comm       communicator,
                                         const ParticleCloud &cloud)
  {
    struct Record
    {
      double        x[3], v[3], mass, offset, gap;
      std::uint64_t key;
    };
    std::vector<Record> mine(cloud.size());
    for (std::size_t i = 0; i < cloud.size(); ++i)
    {
      Record &r = mine[i];
      for (unsigned int d = 0; d < 3; ++d)
      {
        r.x[d] = cloud.position[3 * i + d];
        r.v[d] = cloud.velocity[3 * i + d];
      }
      r.mass   = cloud.mass[i];
      r.offset = cloud.surface_offset[i];
      r.gap    = cloud.surface_gap[i];
      r.key    = cloud.surface_key[i];
    }
    const std::vector<Record> all = all_gather_records(communicator, mine);
    const std::vector<unsigned int> counts
      = all_gather_records(communicator,
                           std::vector<unsigned int>{
                             static_cast<unsigned int>(mine.size())});
    particle_begin.assign(1, 0);
    for (const unsigned int n : counts)
      particle_begin.push_back(particle_begin.back() + n);

    if (!gathered_particles)
      gathered_particles = std::make_shared<ParticleCloud>();
    ParticleCloud    &g = *gathered_particles;
    const std::size_t n = all.size();
    g.position.resize(3 * n);
    g.velocity.resize(3 * n);
    g.force.assign(3 * n, 0.0);
    g.mass.resize(n);
    g.surface_key.resize(n);
    g.surface_offset.resize(n);
    g.surface_gap.resize(n);
    for (std::size_t i = 0; i < n; ++i)
    {
      const Record &r = all[i];
      for (unsigned int d = 0; d < 3; ++d)
      {
        g.position[3 * i + d] = r.x[d];
        g.velocity[3 * i + d] = r.v[d];
      }
      g.mass[i]           = r.mass;
      g.surface_offset[i] = r.offset;
      g.surface_gap[i]    = r.gap;
      g.surface_key[i]    = r.key;
    }
    // Changes whenever any rank's particles do (every change counts up).
    g.revision = Utilities::MPI::sum(cloud.revision, communicator);
  }

  void
  SurfaceContact::scatter_particle_results(ParticleCloud &cloud) const
  {
    const ParticleCloud &g     = *gathered_particles;
    const unsigned int   begin = particle_begin[rank];
    for (std::size_t i = 0; i < cloud.size(); ++i)
    {
      for (unsigned int d = 0; d < 3; ++d)
        cloud.force[3 * i + d] += g.force[3 * (begin + i) + d];
      cloud.surface_key[i]    = g.surface_key[begin + i];
      cloud.surface_offset[i] = g.surface_offset[begin + i];
      cloud.surface_gap[i]    = g.surface_gap[begin + i];
    }
  }

  SurfaceContact::Search
  SurfaceContact::search_state(const SolidModel      &solid,
                               const BoundarySurface &surface,
                               const ParticleCloud   *cloud,
                               const bool             with_nodes) const
  {
    if (!built || built_nodes != with_nodes
        || built_self != self_contact_on(surface) || built_one_pass != one_pass)
      return Search::rebuild;
    // The slaves' indices change with the surface and the particles: a
    // patch first, then the test of how far they moved.
    if (built_surface != surface.revision()
        || built_cloud != (cloud ? cloud->revision : 0)
        || built_n_nodes != nodes.size())
      return Search::patch;
    switch (moved_too_far(solid, cloud))
    {
      case Motion::within:
        return Search::current;
      case Motion::particles:
        return Search::patch_for_particles;
      default:
        return Search::rebuild;
    }
  }

  SurfaceContact::Motion
  SurfaceContact::moved_too_far(const SolidModel    &solid,
                                const ParticleCloud *cloud) const
  {
    // Since its list was made, a node slave may move half the skin and a
    // particle (listed with twice the margin) a whole skin. Each rank
    // checks the slaves it owns (all of them on one rank, or the particles
    // of a replicated cloud), and all take the answer of any.
    const std::size_t n_built    = built_position.size() / 3;
    std::size_t       first_node = 0, last_node = built_n_nodes;
    std::size_t       first_particle = built_n_nodes, last_particle = n_built;
    if (n_ranks > 1)
    {
      // The gathered nodes are in rank order.
      const auto own = std::equal_range(
        nodes.begin(),
        nodes.begin() + built_n_nodes,
        rank,
        [](const auto &a, const auto &b)
        {
          if constexpr (std::is_same_v<std::decay_t<decltype(a)>, NodeSlave>)
            return a.rank < b;
          else
            return a < b.rank;
        });
      first_node = own.first - nodes.begin();
      last_node  = own.second - nodes.begin();
      if (particles_gathered)
      {
        first_particle = built_n_nodes + particle_begin[rank];
        last_particle  = built_n_nodes + particle_begin[rank + 1];
      }
    }
    // The nodes' displacement since their listing (at the full build or a
    // later patch) is at most the largest found at the last check plus
    // the growth of the solid's motion bound since: under half the skin,
    // only the particles are checked. A check that finds every node
    // within sets the bound again from what it found, so that the nodes
    // are not all checked at every step once the bound of the fastest
    // node has passed half the skin (from step 177 of 300 on the
    // debris-cloud benchmark, 2 % of the contact's time); the answers are
    // the same.
    const bool nodes_within
      = displacement_at_check + (solid.motion_bound - motion_at_check)
        < 0.5 * skin * (1 - 1e-9);
    const std::size_t n_own_nodes = nodes_within ? 0 : last_node - first_node;
    const std::size_t n      = n_own_nodes + (last_particle - first_particle);
    const double      limit2 = 0.25 * skin * skin;
    // The worst found, as the rank of its Motion (within < particles <
    // nodes): every rank takes the largest. And the nodes' largest
    // displacement squared.
    const auto worst = [](const Motion m) { return static_cast<unsigned>(m); };
    struct Found
    {
      unsigned int beyond;
      double       largest2;
    };
    const SlaveView          slaves = slave_view(cloud);
    const std::vector<Found> found  = in_order<Found>(
      n,
      [&](const std::size_t   begin,
          const std::size_t   end,
          std::vector<Found> &out)
      {
        Found chunk{0, 0.0};
        for (std::size_t k = begin; k < end; ++k)
        {
          const std::size_t i  = k < n_own_nodes
                                    ? first_node + k
                                    : first_particle + (k - n_own_nodes);
          const double     *p  = slaves.position(i);
          double            d2 = 0;
          for (unsigned int d = 0; d < 3; ++d)
            d2 += std::pow(p[d] - built_position[3 * i + d], 2);
          if (i < built_n_nodes)
            chunk.largest2 = std::max(chunk.largest2, d2);
          if (d2 > (i < built_n_nodes ? limit2 : 4 * limit2))
            chunk.beyond
              = std::max(chunk.beyond,
                         worst(i < built_n_nodes ? Motion::nodes
                                                 : Motion::particles));
        }
        out.push_back(chunk);
      });
    unsigned int beyond   = 0;
    double       largest2 = 0;
    for (const Found &f : found)
    {
      beyond   = std::max(beyond, f.beyond);
      largest2 = std::max(largest2, f.largest2);
    }
    const auto answer
      = [](const unsigned int b) { return static_cast<Motion>(b); };
    // Every node within: the bound starts again from the largest.
    const auto checked = [&](const double largest_squared)
    {
      displacement_at_check = std::sqrt(largest_squared);
      motion_at_check       = solid.motion_bound;
    };
    if (beyond == worst(Motion::nodes) && n_ranks == 1)
      return Motion::nodes;
    if (nodes_within && n_ranks == 1)
      return answer(beyond);
    // On one rank, with no patch since the full build, the slave nodes are
    // the surface nodes, with the same positions then: checked already.
    if (n_ranks == 1 && built_nodes
        && built_n_nodes == solid.surface_nodes.size() && !patched_since_build)
    {
      checked(largest2);
      return answer(beyond);
    }
    // The segments, half the skin since the full build (the grid holds them
    // where they were then): each rank tracks its own surface nodes, and
    // all take the largest.
    const unsigned int *const surface_nodes = solid.surface_nodes.data();
    bool                      beyond_nodes  = false;
    if (!nodes_within)
    {
      const std::vector<double> largest = in_order<double>(
        solid.surface_nodes.size(),
        [&](const std::size_t    begin,
            const std::size_t    end,
            std::vector<double> &out)
        {
          double chunk = 0;
          for (std::size_t k = begin; k < end; ++k)
          {
            double d2 = 0;
            for (unsigned int d = 0, j = 3 * surface_nodes[k]; d < 3; ++d, ++j)
              d2 += std::pow(solid.position.local_element(j)
                               - built_node_position[j],
                             2);
            chunk = std::max(chunk, d2);
          }
          out.push_back(chunk);
        });
      for (const double l : largest)
        largest2 = std::max(largest2, l);
      beyond_nodes = largest2 > limit2;
      if (!beyond_nodes && beyond != worst(Motion::nodes))
        checked(largest2);
    }
    if (beyond_nodes)
      beyond = worst(Motion::nodes);
    if (n_ranks > 1)
      beyond = Utilities::MPI::max(beyond, solid.communicator);
    return answer(beyond);
  }

  void
  SurfaceContact::build_candidates(const SolidModel      &solid,
                                   const BoundarySurface &surface,
                                   const ParticleCloud   *cloud,
                                   const bool             with_nodes,
                                   const bool             patch)
  {
    ++(patch ? patches : searches);
    const auto         &segments = surface.segments();
    const double *const x        = solid.position.begin();
    const std::size_t   n_nodes  = nodes.size();
    const std::size_t   n_slaves = n_nodes + (cloud ? cloud->size() : 0);
    const std::size_t   n_slots  = segments.size();
    const bool          self     = self_contact_on(surface);
    constexpr auto      invalid  = numbers::invalid_unsigned_int;

    // The slave nodes' normals: the mean of the unit normals of their
    // segments on every rank.
    std::vector<double> node_normal;
    if (with_nodes)
    {
      SolidModel::Vector sum;
      sum.reinit(solid.mass);
      for (std::size_t s = 0; s < n_slots; ++s)
      {
        if (!surface.alive(s))
          continue;
        const auto &n = segments[s].nodes;
        double      u[3], w[3], normal[3];
        unit_normal(x + 3 * n[0], x + 3 * n[1], x + 3 * n[2], u, w, normal);
        for (const unsigned int node : n)
          for (unsigned int d = 0; d < 3; ++d)
            sum.local_element(3 * node + d) += normal[d];
      }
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

    // The slots that changed since the last build or patch: their new
    // segments are listed, and the nodes of the old and the new ones (on
    // any rank) took a new normal and get new lists.
    std::vector<bool>          fresh(n_slots, !patch);
    std::vector<std::uint64_t> dirty;
    if (patch)
    {
      for (std::size_t s = 0; s < n_slots; ++s)
      {
        const bool had
          = s < built_keys.size() && built_keys[s] != BoundarySurface::no_key;
        if (had && built_keys[s] == segments[s].key)
          continue;
        if (had)
        {
          // The old segment's nodes from its key (4 times its cell's global
          // index, plus the vertex its face is opposite): the cell is this
          // rank's, failed or not.
          const std::uint64_t key = built_keys[s];
          const unsigned int  e   = solid.global_cells.local_element[key / 4];
          const unsigned int  k   = key % 4;
          for (unsigned int v = 1; v < 4; ++v)
            dirty.push_back(
              solid.global_node_index(solid.connectivity[e][(k + v) % 4]));
        }
        if (surface.alive(s))
        {
          fresh[s] = true;
          added.push_back(s);
          dirty.insert(dirty.end(),
                       segments[s].global_nodes.begin(),
                       segments[s].global_nodes.end());
        }
      }
      if (n_ranks > 1)
        dirty = all_gather_records(solid.communicator, dirty);
      std::sort(dirty.begin(), dirty.end());
      dirty.erase(std::unique(dirty.begin(), dirty.end()), dirty.end());
    }
    else
      added.clear();

    // Segments: centre now, size R (largest distance to a vertex when
    // listed: the depth limit). The segments' nodes move at most half the
    // skin between full builds (moved_too_far). A node slave can touch a
    // segment within a build's life if it is within sqrt(2) R + skin of
    // its centre. A patch comes after the points have moved up to half the
    // skin, and then they may move as much again: twice the skin. A
    // particle may move a whole skin after its listing: twice the skin in
    // builds and patches alike. The full build's grid holds every segment
    // as far as a query can need it, the centres having moved half the
    // skin too.
    UninitializedVector<double> centre(3 * n_slots);
    segment_reach.resize(n_slots, 0.0);
    for_each_index(n_slots,
                   [&](const std::size_t s)
                   {
                     double c[3] = {0, 0, 0};
                     if (surface.alive(s))
                     {
                       const auto &sg = segments[s];
                       for (const unsigned int node : sg.nodes)
                         for (unsigned int d = 0; d < 3; ++d)
                           c[d] += x[3 * node + d] / 3;
                       if (fresh[s])
                       {
                         double reach = 0;
                         for (const unsigned int node : sg.nodes)
                         {
                           double r2 = 0;
                           for (unsigned int d = 0; d < 3; ++d)
                             r2 += std::pow(x[3 * node + d] - c[d], 2);
                           reach = std::max(reach, std::sqrt(r2));
                         }
                         segment_reach[s] = reach;
                       }
                     }
                     std::copy_n(c, 3, &centre[3 * s]);
                   });
    double size_sum = 0;
    for (std::size_t s = 0; s < n_slots; ++s)
      if (surface.alive(s))
        size_sum += segment_reach[s];
    if (!patch)
    {
      const double total
        = Utilities::MPI::sum(double(surface.n_segments()), solid.communicator);
      skin = total > 0
               ? skin_factor * Utilities::MPI::sum(size_sum, solid.communicator)
                   / total
               : 0;
    }
    // Node slaves: the skin in a full build, twice in a patch. Particles,
    // the debris' fast movers, always twice the skin, so that they may move
    // a whole skin before the lists are built again (moved_too_far); a
    // patch lists them all again.
    const double node_margin = patch ? 2 * skin : skin;
    if (!patch)
    {
      std::vector<unsigned int> live;
      for (std::size_t s = 0; s < n_slots; ++s)
        if (surface.alive(s))
          live.push_back(s);
      grid = std::make_shared<SegmentGrid>(
        live,
        centre.data(),
        SegmentGrid::Radii{segment_reach.data(), 2.5 * skin, true});
    }
    // The segments new since the full build, with the patch's reach.
    SegmentGrid news(added,
                     centre.data(),
                     SegmentGrid::Radii{segment_reach.data(), 2 * skin, false});
    // Every segment's frame now, next to its sphere in the grids: the
    // normals and bodies the queries test first (most segments near a
    // slave fail those tests), then its plane and dual vectors. In a
    // patch the full build's grid may hold empty slots and slots a new
    // segment took since.
    const auto frame_of = [&](const unsigned int s, SegmentFrame &g)
    { segment_frame(x, surface, solid.element_body, s, g); };
    grid->update_frames(frame_of);
    news.update_frames(frame_of);

    // Node slaves by name, (rank, local index), increasing in the gathered
    // order (particles are always listed again).
    UninitializedVector<std::uint64_t> ids(n_nodes);
    for (std::size_t i = 0; i < n_nodes; ++i)
      ids[i] = (std::uint64_t(nodes[i].rank) << 32) | nodes[i].local;
    // Where each slave was in the lists (invalid: new, or its node's
    // surroundings changed).
    std::vector<unsigned int> previous(n_slaves, invalid);
    if (patch)
    {
      const std::size_t old_nodes = built_n_nodes;
      for (std::size_t i = 0, j = 0; i < n_nodes; ++i)
      {
        while (j < old_nodes && slave_ids[j] < ids[i])
          ++j;
        if (j < old_nodes && slave_ids[j] == ids[i]
            && !std::binary_search(dirty.begin(), dirty.end(), nodes[i].global))
          previous[i] = j;
      }
    }

    const SlaveView slaves = slave_view(cloud);
    const auto      visit  = [&](const std::size_t  i,
                           const SegmentGrid &in,
                           const bool         only_fresh,
                           const auto        &f)
    {
      const double    *p      = slaves.position(i);
      const NodeSlave *node   = i < n_nodes ? &nodes[i] : nullptr;
      const double     margin = node ? node_margin : 2 * skin;
      in.for_each(
        p,
        [&](const unsigned int s, const SegmentFrame &g)
        {
          // A grid made at this full build holds live segments only.
          if (patch && (only_fresh ? !fresh[s] : !surface.alive(s)))
            return;
          // The cheapest filters first: most segments near a node slave
          // are its own surface's, which faces the same way.
          if (node)
          {
            // Facing each other, within about 80 degrees of head-on
            // (not merely by round-off, as a face's own neighbours at
            // right angles would be).
            const double *m = &node_normal[3 * i];
            const double *n = g.normal;
            if (m[0] * n[0] + m[1] * n[1] + m[2] * n[2] > -0.2)
              return;
            const unsigned int body = g.body;
            if ((!self && body == node->body)
                || !slave_side[node->body * n_bodies + body])
              return;
            // Its own segments, of its own body: read only then (the
            // segments' records are scattered and cold).
            const auto &own = segments[s].global_nodes;
            if (body == node->body
                && std::find(own.begin(), own.end(), node->global) != own.end())
              return;
          }
          const double radius = std::sqrt(2.0) * segment_reach[s] + margin;
          double       d2     = 0;
          for (unsigned int d = 0; d < 3; ++d)
            d2 += std::pow(p[d] - centre[3 * s + d], 2);
          if (d2 > radius * radius)
            return;
          // Within reach of the narrow phase, with the margin: at
          // most R deep (or in front), on this step's plane of the
          // segment.
          const double *const a   = x + 3 * g.vertex;
          const double        gap = g.normal[0] * (p[0] - a[0])
                             + g.normal[1] * (p[1] - a[1])
                             + g.normal[2] * (p[2] - a[2]);
          if (std::abs(gap) > segment_reach[s] + margin)
            return;
          // Nor beside it by more than a quarter of the depth it
          // may reach, once the slave has moved the margin
          // against it.
          const double q[3] = {p[0] - a[0], p[1] - a[1], p[2] - a[2]};
          const double wb   = g.b[0] * q[0] + g.b[1] * q[1] + g.b[2] * q[2];
          const double wc   = g.c[0] * q[0] + g.c[1] * q[1] + g.c[2] * q[2];
          const double w[3] = {1 - wb - wc, wb, wc};
          const double allowed
            = 0.25 * std::min(segment_reach[s], std::abs(gap) + margin)
              + margin;
          if (!beside_within(g.b, g.c, w, allowed * allowed))
            return;
          f(s);
        },
        // The full build's own margin, not the grid's, for a grid it made.
        patch ? -1.0 : margin);
    };

    // One pass: each chunk of slaves lists its candidates in slave order
    // (the same lists on any number of threads); counting then gives each
    // slave's start, and each chunk's list goes to its place (no joined
    // copy of them all first). A slave that keeps
    // its list adds the segments new in this patch; any other is listed
    // against them all (a segment may come twice: no harm).
    struct Entry
    {
      unsigned int slave, segment;
    };
    UninitializedVector<double>     position(3 * n_slaves);
    std::vector<std::vector<Entry>> found;
    in_parts<Entry>(
      n_slaves,
      [&](const std::size_t   begin,
          const std::size_t   end,
          std::vector<Entry> &out)
      {
        for (std::size_t i = begin; i < end; ++i)
        {
          const auto take = [&](const unsigned int s) {
            out.push_back({static_cast<unsigned int>(i), s});
          };
          const unsigned int j = previous[i];
          if (j == invalid)
          {
            std::copy_n(slaves.position(i), 3, &position[3 * i]);
            visit(i, *grid, false, take);
            if (patch)
              visit(i, news, false, take);
            continue;
          }
          std::copy_n(&built_position[3 * j], 3, &position[3 * i]);
          for (unsigned int k = candidate_start[j]; k < candidate_start[j + 1];
               ++k)
            if (surface.alive(candidates[k]))
              take(candidates[k]);
          visit(i, news, true, take);
        }
      },
      found);

    built               = true;
    patched_since_build = patch;
    built_nodes         = with_nodes;
    built_self          = self;
    built_one_pass      = one_pass;
    built_surface       = surface.revision();
    built_cloud         = cloud ? cloud->revision : 0;
    built_n_nodes       = n_nodes;
    built_position      = std::move(position);
    slave_ids           = std::move(ids);
    if (!patch)
    {
      motion_at_check         = solid.motion_bound;
      displacement_at_check   = 0;
      const double *const now = solid.position.begin();
      built_node_position.resize(3 * solid.n_owned_nodes());
      for_each_index(built_node_position.size(),
                     [&](const std::size_t k)
                     { built_node_position[k] = now[k]; });
    }
    built_keys.resize(n_slots);
    for_each_index(n_slots,
                   [&](const std::size_t s)
                   { built_keys[s] = segments[s].key; });
    candidate_start.assign(n_slaves + 1, 0);
    for (const auto &part : found)
      for (const Entry &e : part)
        ++candidate_start[e.slave + 1];
    for (std::size_t i = 0; i < n_slaves; ++i)
      candidate_start[i + 1] += candidate_start[i];
    // Chunk k's entries start at its first slave's.
    candidates.resize(candidate_start.back());
    each_part(found.size(),
              [&](const std::size_t k)
              {
                unsigned int at = candidate_start[k * chunk_size];
                for (const Entry &e : found[k])
                  candidates[at++] = e.segment;
              });
    index_listed(surface);
  }

  void
  SurfaceContact::update_listed_frames(const SolidModel &solid)
  {
    using L                  = lanes::Lanes;
    constexpr unsigned int W = lanes::n_lanes;
    const double *const    x = solid.position.begin();
    const std::size_t      n_x
      = solid.position.locally_owned_size()
        + solid.position.get_partitioner()->n_ghost_indices();
    // Four segments at a time, segment_frame()'s arithmetic lane by lane;
    // from what index_listed() copied (the surface's segment records
    // are in slot order, scattered in memory): the lists are indexed again
    // whenever the surface changes, so keys, nodes and reaches are current.
    const auto load = [&](const std::size_t block, L(&corner)[3][3])
      __attribute__((always_inline))
    {
      const ListedBlock &lb           = listed_blocks[block];
      const unsigned int(&node)[3][W] = lb.node;
      // A node's x, y, z and the next value in one load each, then a
      // transpose (not 12 loads into lanes), unless the last node of the
      // vector is among the block's.
      const bool whole = 3 * std::size_t(lb.highest) + 4 <= n_x;
      for (unsigned int a = 0; a < 3; ++a)
      {
        if (whole)
        {
          L rows[4];
          lanes::transpose_load(x + 3 * node[a][0],
                                x + 3 * node[a][1],
                                x + 3 * node[a][2],
                                x + 3 * node[a][3],
                                rows);
          for (unsigned int d = 0; d < 3; ++d)
            corner[a][d] = rows[d];
        }
        else
          for (unsigned int d = 0; d < 3; ++d)
            corner[a][d] = L{x[3 * node[a][0] + d],
                             x[3 * node[a][1] + d],
                             x[3 * node[a][2] + d],
                             x[3 * node[a][3] + d]};
      }
    };
    // Whole halves of records, the lanes transposed: the normal and its
    // level, each dual and its level (lane by lane, each value had been
    // extracted and stored alone: a third of this loop's time). What
    // index_listed() set (the reach, the key, the nodes) is not written
    // again. The arrays hold whole blocks.
    const auto store = [&](const std::size_t block,
                           const L(&corner)[3][3],
                           const L(&normal)[3],
                           const L(&b)[3],
                           const L(&c)[3]) __attribute__((always_inline))
    {
      ListedPlane *const plane = &listed_planes[W * block];
      ListedDual *const  dual  = &listed_duals[W * block];
      const L(&a)[3]           = corner[0];
      const L planes[4]  = {normal[0], normal[1], normal[2], dot3(normal, a)};
      const L duals_b[4] = {b[0], b[1], b[2], dot3(b, a)};
      const L duals_c[4] = {c[0], c[1], c[2], dot3(c, a)};
      lanes::transpose_store(planes,
                             plane[0].normal,
                             plane[1].normal,
                             plane[2].normal,
                             plane[3].normal);
      lanes::transpose_store(
        duals_b, dual[0].b, dual[1].b, dual[2].b, dual[3].b);
      lanes::transpose_store(
        duals_c, dual[0].c, dual[1].c, dual[2].c, dual[3].c);
    };
    // Two blocks at a time, both computed before either is stored: the
    // root and the division of one block then run while the other's wait
    // (one block alone left a third of this loop waiting on them).
    const std::size_t n_blocks = listed_blocks.size();
    parallel::apply_to_subranges(
      std::size_t(0),
      (n_blocks + 1) / 2,
      [&](const std::size_t begin, const std::size_t end)
      {
        for (std::size_t pair = begin; pair < end; ++pair)
        {
          const std::size_t first = 2 * pair;
          const bool        both  = first + 1 < n_blocks;
          // The pair of blocks_ahead blocks on: its nodes' positions, and
          // its frames' lines to be written (32 bytes at a time, so each
          // line is read first).
          if (first + blocks_ahead + 1 < n_blocks)
            for (std::size_t k = first + blocks_ahead;
                 k < first + blocks_ahead + 2;
                 ++k)
            {
              for (unsigned int a = 0; a < 3; ++a)
                for (unsigned int l = 0; l < W; ++l)
                  __builtin_prefetch(x + 3 * listed_blocks[k].node[a][l]);
              for (unsigned int l = 0; l < W; ++l)
              {
                __builtin_prefetch(&listed_planes[W * k + l], 1);
                __builtin_prefetch(&listed_duals[W * k + l], 1);
              }
            }
          L corner[2][3][3], normal[2][3], b[2][3], c[2][3];
          load(first, corner[0]);
          if (both)
            load(first + 1, corner[1]);
          plane_and_duals(
            corner[0][0], corner[0][1], corner[0][2], normal[0], b[0], c[0]);
          if (both)
            plane_and_duals(
              corner[1][0], corner[1][1], corner[1][2], normal[1], b[1], c[1]);
          store(first, corner[0], normal[0], b[0], c[0]);
          if (both)
            store(first + 1, corner[1], normal[1], b[1], c[1]);
        }
      },
      std::size_t(128));
  }

  void
  SurfaceContact::index_listed(const BoundarySurface &surface)
  {
    constexpr auto            none = numbers::invalid_unsigned_int;
    constexpr unsigned int    W    = lanes::n_lanes;
    std::vector<unsigned int> place(surface.segments().size(), none);
    listed_slots.clear();
    listed_slots.reserve(surface.segments().size());
    // Each slave's list in whole fours for the narrow phase, filled up
    // with the sentinel (the last listed plane, behind which no slave is).
    const std::size_t n_slaves = candidate_start.size() - 1;
    frame_start.resize(n_slaves + 1);
    frame_start[0] = 0;
    for (std::size_t i = 0; i < n_slaves; ++i)
      frame_start[i + 1]
        = frame_start[i]
          + (candidate_start[i + 1] - candidate_start[i] + W - 1) / W * W;
    // Touched first on all threads, then filled in listing order, which
    // only one thread can follow.
    candidate_frame.resize(frame_start.back());
    for_each_index(candidate_frame.size(),
                   [&](const std::size_t f) { candidate_frame[f] = none; });
    for (std::size_t i = 0; i < n_slaves; ++i)
      for (unsigned int k = candidate_start[i], f = frame_start[i];
           k < candidate_start[i + 1];
           ++k, ++f)
      {
        unsigned int &j = place[candidates[k]];
        if (j == none)
        {
          j = listed_slots.size();
          listed_slots.push_back(candidates[k]);
        }
        candidate_frame[f] = j;
      }
    const std::size_t n = listed_slots.size();
    for_each_index(candidate_frame.size(),
                   [&](const std::size_t f)
                   {
                     if (candidate_frame[f] == none)
                       candidate_frame[f] = n;
                   });
    // What does not change until the next build or patch. An empty slot
    // keeps no plane; a live one its reach, its plane set every step
    // (update_listed_frames). And the sentinel (find_hits), in whole
    // blocks (update_listed_frames), each written whole here first, on all
    // threads.
    listed_rate.resize(n);
    const std::size_t n_blocks = n / W + 1;
    listed_planes.resize(W * n_blocks);
    listed_duals.resize(W * n_blocks);
    listed_blocks.resize(n_blocks);
    const auto &segments = surface.segments();
    for_each_index(
      n_blocks,
      [&](const std::size_t block)
      {
        ListedBlock lb;
        for (unsigned int l = 0; l < W; ++l)
        {
          const std::size_t j     = W * block + l;
          ListedPlane      &plane = listed_planes[j];
          plane                   = ListedPlane{};
          listed_duals[j]         = ListedDual{};
          bool live               = false;
          if (j < n)
          {
            const unsigned int s  = listed_slots[j];
            const auto        &sg = segments[s];
            std::copy_n(sg.nodes.begin(), 3, plane.nodes);
            plane.key      = sg.key;
            live           = sg.key != BoundarySurface::no_key;
            listed_rate[j] = live ? element_rate[sg.element] : 0;
            if (live && s < segment_reach.size())
              plane.reach = segment_reach[s];
          }
          for (unsigned int a = 0; a < 3; ++a)
          {
            lb.node[a][l] = live ? plane.nodes[a] : 0;
            lb.highest    = std::max(lb.highest, lb.node[a][l]);
          }
        }
        listed_blocks[block] = lb;
      },
      256);
  }

  void
  SurfaceContact::nearest_beside(const double      *x,
                                 const double      *p,
                                 const unsigned int first,
                                 const unsigned int last,
                                 Nearest           &best) const
  {
    const auto consider = [&](const unsigned int j, const Projection &h)
    {
      const double        distance2 = h.gap * h.gap + h.lateral * h.lateral;
      const std::uint64_t key       = listed_planes[j].key;
      if (distance2 > best.distance2
          || (distance2 == best.distance2 && key > best.key))
        return;
      best.distance2 = distance2;
      best.at        = j;
      best.key       = key;
      best.gap       = h.gap;
      std::copy_n(h.weights, 3, best.weights);
    };
    // From this step's plane: behind it, and within its reach.
    const auto behind = [&](const unsigned int j)
    {
      const ListedPlane &g   = listed_planes[j];
      const double       gap = dot3(g.normal, p) - g.level;
      return gap < 0 && gap >= -g.reach ? gap : 0.0;
    };
    const auto try_beside = [&](const unsigned int j)
    {
      Projection h;
      h.gap = behind(j);
      if (h.gap == 0)
        return;
      // Relative to the vertex a (the plane's level is n . a).
      const ListedPlane        &g     = listed_planes[j];
      const unsigned int *const nodes = g.nodes;
      const double *const       a     = x + 3 * nodes[0];
      double                    proj[3], u[3], w[3];
      for (unsigned int d = 0; d < 3; ++d)
      {
        proj[d] = p[d] - a[d] - h.gap * g.normal[d];
        u[d]    = x[3 * nodes[1] + d] - a[d];
        w[d]    = x[3 * nodes[2] + d] - a[d];
      }
      closest_on_edges(proj, u, w, h);
      if (h.lateral <= -0.25 * h.gap)
        consider(j, h);
    };
    // Those near enough beside are projected; all it is behind if more
    // than max_beside are.
    constexpr unsigned int max_beside = 16;
    unsigned int           beside[max_beside], n_beside = 0;
    bool                   too_many = false;
    for (unsigned int k = first; k < last && !too_many; ++k)
    {
      const unsigned int j   = candidate_frame[k];
      const double       gap = behind(j);
      if (gap == 0)
        continue;
      const ListedDual &dual = listed_duals[j];
      const double      wb   = dot3(dual.b, p) - dual.b_level;
      const double      wc   = dot3(dual.c, p) - dual.c_level;
      const double      w[3] = {1 - wb - wc, wb, wc};
      // Most slaves beside a triangle are too far beside it to
      // need the projection.
      if (!beside_within(dual.b, dual.c, w, 0.0625 * gap * gap * (1 + 1e-9)))
        continue;
      if (n_beside < max_beside)
        beside[n_beside++] = j;
      else
        too_many = true;
    }
    if (too_many)
      for (unsigned int k = first; k < last; ++k)
        try_beside(candidate_frame[k]);
    else
      for (unsigned int k = 0; k < n_beside; ++k)
        try_beside(beside[k]);
  }

  void
  SurfaceContact::find_hits(const SolidModel    &solid,
                            const ParticleCloud *cloud,
                            const double         previous_step,
                            const ChunkHits     *found)
  {
    const double *const x        = solid.position.begin();
    const double *const v        = solid.velocity.begin();
    const double *const m        = solid.mass.begin();
    const std::size_t   n_slaves = candidate_start.size() - 1;
    const SlaveView     slaves   = slave_view(cloud);
    // Read through these, not the members: a store into a hit might alias
    // a vector's own pointers for all the compiler knows, which reloaded
    // them at every candidate.
    const ListedPlane *const  planes = listed_planes.data();
    const ListedDual *const   duals  = listed_duals.data();
    const double *const       rates  = listed_rate.data();
    const unsigned int *const frames = candidate_frame.data();
    const unsigned int *const starts = frame_start.data();
    // No candidate over its triangle in a lane yet (a segment's key is
    // four times its element's index and its face, far below).
    constexpr long long no_lane_key = std::numeric_limits<long long>::max();
    in_parts<Hit>(
      n_slaves,
      [&](const std::size_t begin, const std::size_t end, std::vector<Hit> &out)
      {
        for (std::size_t i = begin; i < end; ++i)
        {
          if (i + slaves_ahead < end)
            for (unsigned int k = starts[i + slaves_ahead];
                 k < starts[i + slaves_ahead + 1];
                 ++k)
            {
              __builtin_prefetch(planes + frames[k]);
              __builtin_prefetch(duals + frames[k]);
            }
          if (starts[i] == starts[i + 1])
            continue;
          const double *p = slaves.position(i);
          // The nearest candidate (the smaller key between equally near
          // ones): over its triangle, behind its plane and not deeper than
          // the segment's size. Failing that, one beside its triangle by at
          // most a quarter of the depth: where a slightly bent surface
          // leaves gaps between the triangles' prisms (the dead zones of
          // node-to-segment contact) and at the edge of a face.
          Nearest best;
          best.distance2 = std::numeric_limits<double>::max();
          best.key       = no_segment;
          best.at        = 0;
          // Beside a triangle by at most 1e-6 of an altitude is over it, at
          // the depth of its plane, with its weights clamped (the contact
          // point moves by that much; the distance by a part in 1e12 of the
          // element's size squared). Matching meshes put every slave on an
          // edge or a vertex, and the slightly bent surfaces of a pressed
          // stack leave most slaves in the dead zones between the
          // triangles' prisms within 1e-11 to 1e-6 of an altitude beside
          // one of them (histogram of the full-model stack); the edge
          // projection is left for the few really beside.
          constexpr double over = -1e-6;

          // Four candidates at a time, the list filled up to whole fours
          // with the sentinel plane, which no slave is behind (no scalar
          // remainder); each lane keeps its nearest over-triangle
          // candidate by selects. A slave at a vertex of a pressed
          // interface is behind and over four or more triangles, which a
          // branch and a call each had tested one by one (this loop and
          // the fill took 5 % off the contact's time on the debris-cloud
          // benchmark).
          using L                      = lanes::Lanes;
          using Keys                   = lanes::Integers;
          constexpr unsigned int W     = lanes::n_lanes;
          const unsigned int     first = starts[i], last = starts[i + 1];
          L                      lane_distance2
            = lanes::splat<L>(std::numeric_limits<double>::max());
          // Each in its register: an array of lanes set to {} had been
          // zeroed through the stack (a microcoded string store per slave,
          // 7 % of this loop's time).
          L lane_gap = lanes::splat<L>(0.0), lane_w0 = lane_gap,
            lane_wb = lane_gap, lane_wc = lane_gap;
          Keys lane_key   = lanes::splat_integer(no_lane_key);
          Keys lane_at    = lanes::splat_integer(0);
          bool any_behind = false;
          for (unsigned int k = first; k < last; k += W)
          {
            const unsigned int *const s = frames + k;
            // The normals and levels: the first half of each record.
            L g[4];
            lanes::transpose_load(planes[s[0]].normal,
                                  planes[s[1]].normal,
                                  planes[s[2]].normal,
                                  planes[s[3]].normal,
                                  g);
            const L gap = dot3(g, p) - g[3];
            // Most lanes of a slave in front of its surface.
            if (lanes::bits(gap < 0) == 0)
              continue;
            // The reaches and keys, from the second halves: (reach, key)
            // of lanes 0 and 2, of 1 and 3, then their evens and odds.
            using Index = lanes::Integers;
            const L even
              = lanes::pair_load(&planes[s[0]].reach, &planes[s[2]].reach);
            const L odd
              = lanes::pair_load(&planes[s[1]].reach, &planes[s[3]].reach);
            const L    reach = __builtin_shuffle(even, odd, Index{0, 4, 2, 6});
            const Keys key   = reinterpret_cast<Keys>(
              __builtin_shuffle(even, odd, Index{1, 5, 3, 7}));
            const auto behind = (gap < 0) & (gap >= -reach);
            if (lanes::bits(behind) == 0)
              continue;
            any_behind = true;
            L d[4], e[4];
            lanes::transpose_load(
              duals[s[0]].b, duals[s[1]].b, duals[s[2]].b, duals[s[3]].b, d);
            lanes::transpose_load(
              duals[s[0]].c, duals[s[1]].c, duals[s[2]].c, duals[s[3]].c, e);
            const L    wb       = dot3(d, p) - d[3];
            const L    wc       = dot3(e, p) - e[3];
            const L    w0       = 1 - wb - wc;
            const L    distance = gap * gap;
            const auto nearer
              = behind & (w0 >= over) & (wb >= over) & (wc >= over)
                & ((distance < lane_distance2)
                   | ((distance == lane_distance2) & (key < lane_key)));
            // std::max(w, 0.0), as the weights of the scalar narrow phase
            // had been, -0 kept.
            const L zero   = lanes::splat<L>(0.0);
            lane_distance2 = nearer ? distance : lane_distance2;
            lane_gap       = nearer ? gap : lane_gap;
            lane_key       = nearer ? key : lane_key;
            lane_at        = nearer ? Keys{s[0], s[1], s[2], s[3]} : lane_at;
            lane_w0        = nearer ? (w0 < 0 ? zero : w0) : lane_w0;
            lane_wb        = nearer ? (wb < 0 ? zero : wb) : lane_wb;
            lane_wc        = nearer ? (wc < 0 ? zero : wc) : lane_wc;
          }
          if (!any_behind) // in front of every plane
            continue;
          // The lanes' nearest (the smaller key between equally near ones;
          // no two lanes hold one segment, so it is one lane's), in every
          // lane after two rounds of swaps: neighbours, then halves. A
          // branch per lane had been mispredicted as often as taken.
          for (const Keys swap : {Keys{1, 0, 3, 2}, Keys{2, 3, 0, 1}})
          {
            const L other_distance2 = __builtin_shuffle(lane_distance2, swap);
            const Keys other_key    = __builtin_shuffle(lane_key, swap);
            const auto take         = (other_distance2 < lane_distance2)
                              | ((other_distance2 == lane_distance2)
                                 & (other_key < lane_key));
            lane_distance2 = take ? other_distance2 : lane_distance2;
            lane_key       = take ? other_key : lane_key;
            lane_at        = take ? __builtin_shuffle(lane_at, swap) : lane_at;
            lane_gap = take ? __builtin_shuffle(lane_gap, swap) : lane_gap;
            lane_w0  = take ? __builtin_shuffle(lane_w0, swap) : lane_w0;
            lane_wb  = take ? __builtin_shuffle(lane_wb, swap) : lane_wb;
            lane_wc  = take ? __builtin_shuffle(lane_wc, swap) : lane_wc;
          }
          const bool inside
            = lane_key[0] != no_lane_key; // weights to be normalised
          if (inside)
          {
            best.distance2  = lane_distance2[0];
            best.key        = lane_key[0];
            best.gap        = lane_gap[0];
            best.weights[0] = lane_w0[0];
            best.weights[1] = lane_wb[0];
            best.weights[2] = lane_wc[0];
            best.at         = lane_at[0];
          }

          // Behind some plane, over no triangle: beside one, or none.
          if (!inside)
          {
            nearest_beside(x, p, first, last, best);
            if (best.key == no_segment)
              continue;
          }
          if (inside)
          {
            const double sum
              = best.weights[0] + best.weights[1] + best.weights[2];
            for (double &weight : best.weights)
              weight /= sum;
          }
          // Each field set once, element by element: value-initialised
          // by emplace_back() and filled by std::copy_n, a new record had
          // been zeroed and its normal and nodes copied by calls into the
          // library (the lists might alias the hits for all the compiler
          // knew): 4 % of the contact's instructions.
          Hit &hit                 = out.emplace_back(Hit::unset);
          hit.distance2            = best.distance2;
          hit.key                  = best.key;
          hit.gap                  = best.gap;
          hit.slave                = i;
          hit.rank                 = rank;
          const ListedPlane &plane = planes[best.at];
          for (unsigned int a = 0; a < 3; ++a)
          {
            hit.weights[a] = best.weights[a];
            hit.normal[a]  = plane.normal[a];
            hit.nodes[a]   = plane.nodes[a];
          }
          hit.listed = best.at;
        }
        // The contact points' masses and velocities, the segments' element
        // rates, and where the slaves were against their planes, in a loop
        // of their own: the masses and rates are cold at every step (the
        // element kernel's sweep has passed since), and a slave's search
        // held so many instructions that its reads of them had been the
        // only ones in flight (the rate's, read in the search, had stalled
        // it: 15 ms of the debris cloud's 300 steps on one thread).
        for (Hit &hit : out)
        {
          const std::size_t i            = hit.slave;
          double            inverse_mass = 0, velocity[3] = {0, 0, 0};
          for (unsigned int a = 0; a < 3; ++a)
          {
            const unsigned int n = hit.nodes[a];
            inverse_mass += hit.weights[a] * hit.weights[a] / m[3 * n];
            for (unsigned int d = 0; d < 3; ++d)
              velocity[d] += hit.weights[a] * v[3 * n + d];
          }
          // The reduced mass of the slave and the contact point.
          hit.reduced_mass = 1 / (1 / slaves.mass(i) + inverse_mass);
          hit.element_rate = rates[hit.listed];
          std::copy_n(velocity, 3, hit.point_velocity);
          // The depth the penalty ignores (the slave's state of the last
          // step is read here, where the hit's own fields are in cache,
          // not once more in the law). The same segment: the ignored depth
          // follows the slave out. A new one: the penalty's gap goes on
          // from the last step's (0 if none) by the slave's motion
          // relative to the new plane, so a slave that was already behind
          // it (it was there before the segment was, or it passes from one
          // segment to another) gets no kick.
          const ContactState last = slaves.last_state(i);
          if (last.key == hit.key)
          {
            hit.offset = std::min(0.0, std::max(last.offset, hit.gap));
            continue;
          }
          // Where the slave was against this plane at the previous step
          // (positions x - dt v): the contact point's motion stands for the
          // plane's, which leaves out the plane's turn in that step (an
          // error of the gap times the angle). Matching meshes tie the
          // triangles around a vertex up to rounding, so most contacts take
          // a new one at every step; the plane of the previous positions,
          // made exactly, had cost 3.5 % of the contact's instructions on
          // the elastic stack.
          const double *vs = slaves.velocity(i);
          const double  previous_gap
            = hit.gap
              - previous_step
                  * ((vs[0] - velocity[0]) * hit.normal[0]
                     + (vs[1] - velocity[1]) * hit.normal[1]
                     + (vs[2] - velocity[2]) * hit.normal[2]);
          const double last_gap = last.key == no_segment ? 0.0 : last.gap;
          hit.offset            = std::min(0.0, previous_gap - last_gap);
        }
        if (found)
          (*found)(begin / chunk_size, out);
      },
      hit_parts);
  }

  void
  SurfaceContact::nearest_hits_of_all_ranks(const MPI_Comm communicator)
  {
    join(hit_parts, own_hits);
    all_gather_records(communicator, own_hits, gathered_hits);
    // Each rank's hits come in slave order (one per slave at most): the
    // gathered list is a few sorted runs, merged here (sorting the
    // hit records had been 4.5 % of a 2-rank contact scene's run).
    std::vector<std::size_t> head, end;
    for (std::size_t k = 0; k < gathered_hits.size(); ++k)
      if (k == 0 || gathered_hits[k].slave <= gathered_hits[k - 1].slave)
      {
        if (k > 0)
          end.push_back(k);
        head.push_back(k);
      }
    end.push_back(gathered_hits.size());
    const auto before = [](const Hit &a, const Hit &b)
    {
      if (a.slave != b.slave)
        return a.slave < b.slave;
      if (a.distance2 != b.distance2)
        return a.distance2 < b.distance2;
      return a.key < b.key;
    };
    hits.clear();
    while (true)
    {
      std::size_t best = head.size();
      for (std::size_t r = 0; r < head.size(); ++r)
        if (head[r] < end[r]
            && (best == head.size()
                || before(gathered_hits[head[r]], gathered_hits[head[best]])))
          best = r;
      if (best == head.size())
        break;
      const Hit &h = gathered_hits[head[best]++];
      if (hits.empty() || hits.back().slave != h.slave)
        hits.push_back(h);
    }
  }

  void
  SurfaceContact::add_forces(SolidModel            &solid,
                             const BoundarySurface &surface,
                             ParticleCloud         *local_cloud,
                             const bool             cloud_is_distributed,
                             const double           previous_step,
                             const double           dt)
  {
    mine.spring_energy   = 0;
    mine.max_penetration = 0;
    mine.normal_force    = 0;
    // A distributed cloud: every rank sees every particle as a slave,
    // gathered as the surface nodes are; each particle's force and contact
    // state go back to its owner at the end.
    const bool     gathered = local_cloud && cloud_is_distributed;
    ParticleCloud *cloud    = local_cloud;
    particles_gathered      = gathered;
    if (gathered)
    {
      gather_particle_slaves(solid.communicator, *local_cloud);
      cloud = gathered_particles.get();
    }
    const bool        with_nodes  = nodes_are_slaves(surface);
    const std::size_t n_particles = cloud ? cloud->size() : 0;
    if (!with_nodes && n_particles == 0)
    {
      // The search is skipped entirely: one body that cannot touch
      // itself, no debris.
      nodes.clear();
      built         = false;
      refresh_valid = false;
      ++contact_step; // no node is in contact
      return;
    }
    if (with_nodes)
      gather_node_slaves(solid, false);
    else
    {
      nodes.clear();
      refresh_valid = false;
    }
    // A build or a patch reads every segment's plane (the normals, the
    // filters); the narrow phase the listed segments' only.
    const Search state = search_state(solid, surface, cloud, with_nodes);
    if (state != Search::current)
    {
      if (!nodes_current)
        gather_node_slaves(solid, true);
      build_candidates(
        solid, surface, cloud, with_nodes, state != Search::rebuild);
    }
    // After a patch for a changed surface or cloud, the motion on the new
    // indices (the patch listed the particles again, not the nodes).
    if (state == Search::patch && moved_too_far(solid, cloud) == Motion::nodes)
      build_candidates(solid, surface, cloud, with_nodes, false);
    if (frame_start.size() != candidate_start.size()) // after a restart
      index_listed(surface);
    update_listed_frames(solid);
    const bool         parallel_run = n_ranks > 1;
    SolidModel::Vector reactions;
    if (parallel_run)
      reactions.reinit(solid.force);
    double *const f = parallel_run ? reactions.begin() : solid.force.begin();

    std::vector<std::uint64_t> particle_key(n_particles, no_segment);
    std::vector<double>        particle_offset(n_particles, 0.0),
      particle_gap(n_particles, 0.0);

    // Each contact's law on any thread, by parts of the hits; then, in hit
    // order, what two contacts may share (the forces on nodes, which may be
    // one's slave and another's segment node) and the sums, exactly as one
    // loop over the hits would make them.
    // sqrt(k mu) = sqrt(kappa) mu / dt_e; no division or root per contact
    // but the reduced mass's.
    const double           root_penalty = std::sqrt(penalty_factor);
    const double           inverse_dt   = 1 / dt;
    constexpr auto         none         = numbers::invalid_unsigned_int;
    constexpr unsigned int W            = lanes::n_lanes;
    // The slave's side of a hit, and whether this rank applies its force:
    // it holds the slave (a copy of a replicated cloud's particle counts)
    // or the segment; other ranks' slaves without candidates here may have
    // stale records. On one rank read from the compact index, not the
    // slave's record.
    struct Side
    {
      bool          is_node;
      std::size_t   j; ///< the particle, if not a node
      unsigned int  local;
      bool          own_particle; ///< of this rank's part of a gathered cloud
      bool          here;
      const double *vs;
    };
    // Of a gathered cloud, this rank's part [begin, end).
    struct OwnParticles
    {
      bool        gathered;
      std::size_t begin, end;
    };
    // Written field by field into its lane's record, where the law reads
    // it: a Side made on the stack and copied there had been loaded as one
    // vector right after its narrow stores, a load that waits for them and
    // every older store to drain (the law's hottest instruction, 80 % of
    // its samples on two threads).
    const auto set_side = [](const SlaveView    &slaves,
                             const OwnParticles &own,
                             const Hit          &h,
                             Side               &side)
    {
      side.is_node      = slaves.is_node(h.slave);
      side.j            = h.slave - slaves.n_nodes;
      side.local        = side.is_node ? slaves.owned_local(h.slave) : none;
      side.own_particle = !side.is_node && own.gathered && side.j >= own.begin
                          && side.j < own.end;
      side.here = side.is_node ? side.local != none
                               : !own.gathered || side.own_particle;
      side.vs   = slaves.velocity(h.slave);
    };
    // What the passes below read, in the locals of each part: through the
    // members and captures, every pointer had been loaded again at every
    // hit (after a store the compiler could not tell apart from it).
    const SlaveView    slave_records = slave_view(cloud);
    const OwnParticles own_particles
      = gathered
          ? OwnParticles{true, particle_begin[rank], particle_begin[rank + 1]}
          : OwnParticles{false, 0, 0};
    const Law          node_law = body_law, particle_law = debris_law;
    const unsigned int this_rank = rank;
    // A part's hits in order: each contact's state and gap; the law of the
    // pressed ones four at a time, in vector lanes (its divisions and
    // root, one after another in each contact, had been most of a
    // contact's time), as soon as four are gathered; then their records
    // and the sums, in hit order. The four are kept on the stack: in a
    // vector of blocks for the part, every block had been written and
    // read again cold, after the element kernel's sweep.
    const auto law_of_part
      = [&](const Hit *const first, const std::size_t n_hits, AppliedPart &out)
    {
      const SlaveView      slaves    = slave_records;
      const OwnParticles   own       = own_particles;
      const unsigned int   here_rank = this_rank;
      const std::uint64_t  written   = slaves.step + 1;
      const double         kappa     = penalty_factor;
      ContactState *const  states    = node_state.data();
      std::uint64_t *const p_key     = particle_key.data();
      double *const        p_offset  = particle_offset.data();
      double *const        p_gap     = particle_gap.data();
      double *const particle_force   = cloud ? cloud->force.data() : nullptr;
      out.applied.resize(n_hits);
      Applied *const records   = out.applied.data();
      std::size_t    n_applied = 0;
      // The sums in registers: a store into a record might alias them for
      // all the compiler knows, and each had waited on its own store and
      // reload (a fifth of the law's samples).
      double pending = 0, spring_energy = 0, max_penetration = 0,
             normal_force = 0;

      using L = lanes::Lanes;
      const auto put
        = [](const L y, double(&x)[W]) { __builtin_memcpy(x, &y, sizeof(L)); };
      LawBlock block;
      // The block's contacts, and past the last one a unit mass at rest.
      Hit rest{};
      rest.reduced_mass                  = 1;
      static constexpr double at_rest[3] = {0, 0, 0};
      const Law               no_law{};
      const Hit              *lane_hit[W];
      const double           *lane_vs[W];
      const Law              *lane_law[W];
      Side                    lane_side[W];
      // Up to four pressed contacts gathered, their law, then their records
      // and sums in order.
      std::size_t n = 0;
      while (true)
      {
        unsigned int n_lanes = 0;
        for (; n < n_hits && n_lanes < W; ++n)
        {
          const Hit &h = first[n];
          // Kept only if pressed: the next hit may take the lane.
          Side &side = lane_side[n_lanes];
          set_side(slaves, own, h, side);
          if (!side.here && h.rank != here_rank)
            continue;
          const std::size_t j      = side.j;
          const double      offset = h.offset;
          const double      gap    = h.gap - offset;
          if (side.is_node)
          {
            if (side.local != none)
            {
              // One hit per slave: any part may write its state (its hit
              // read the last one in find_hits(), before the part's law,
              // and no other reads it). Field by field:
              // an aggregate built on the stack and copied had stalled on
              // store forwarding (11 % of this loop's samples).
              ContactState &state = states[side.local];
              state.key           = h.key;
              state.offset        = offset;
              state.gap           = std::min(gap, 0.0);
              state.step          = written;
            }
          }
          else
          {
            p_key[j]    = h.key;
            p_offset[j] = offset;
            p_gap[j]    = std::min(gap, 0.0);
          }
          if (gap >= 0)
            continue;
          const unsigned int l = n_lanes++;
          lane_hit[l]          = &h;
          lane_vs[l]           = side.vs;
          lane_law[l]          = side.is_node ? &node_law : &particle_law;
        }
        if (n_lanes == 0)
          break;
        for (unsigned int l = n_lanes; l < W; ++l)
        {
          lane_hit[l] = &rest;
          lane_vs[l]  = at_rest;
          lane_law[l] = &no_law;
        }
        // Each input into its lanes straight from the records, with the
        // same arithmetic lane by lane as one contact alone (not written
        // lane by lane into a block and read back at once as vectors, a
        // read that can wait on store forwarding).
        const auto gather = [](const auto &value) {
          return L{value(0), value(1), value(2), value(3)};
        };
        const L mu   = gather([&](const unsigned int l)
                            { return lane_hit[l]->reduced_mass; });
        const L rate = gather([&](const unsigned int l)
                              { return lane_hit[l]->element_rate; });
        const L gap
          = gather([&](const unsigned int l) { return lane_hit[l]->gap; })
            - gather([&](const unsigned int l) { return lane_hit[l]->offset; });
        const L damping = gather([&](const unsigned int l)
                                 { return lane_law[l]->damping_ratio; });
        const L friction
          = gather([&](const unsigned int l) { return lane_law[l]->friction; });
        L v_rel[3], normal[3];
        for (unsigned int d = 0; d < 3; ++d)
        {
          v_rel[d] = gather([&](const unsigned int l) { return lane_vs[l][d]; })
                     - gather([&](const unsigned int l)
                              { return lane_hit[l]->point_velocity[d]; });
          normal[d] = gather([&](const unsigned int l)
                             { return lane_hit[l]->normal[d]; });
        }
        const L k  = kappa * mu * rate * rate;
        L       vn = lanes::splat<L>(0.0);
        for (unsigned int d = 0; d < 3; ++d)
          vn += v_rel[d] * normal[d];
        // The dashpot may pull while the slave is inside (the exact
        // restitution of a spring-dashpot; see Ground).
        const L fn = -k * gap - 2 * damping * root_penalty * mu * rate * vn;
        L       ft[3], t2 = lanes::splat<L>(0.0);
        const L stopping = -mu * inverse_dt;
        for (unsigned int d = 0; d < 3; ++d)
        {
          ft[d] = stopping * (v_rel[d] - vn * normal[d]);
          t2 += ft[d] * ft[d];
        }
        const L    limit = friction * (fn < 0 ? lanes::splat<L>(0.0) : fn);
        const auto slip  = t2 > limit * limit;
        const L    scale = limit / lanes::sqrt(t2);
        for (unsigned int d = 0; d < 3; ++d)
        {
          const L force = fn * normal[d] + (slip ? ft[d] * scale : ft[d]);
          put(force, block.force[d]);
          put(force + k * gap * normal[d], block.beyond_spring[d]);
        }
        put(fn, block.fn);
        put(k, block.k);
        put(gap, block.gap);

        for (unsigned int l = 0; l < n_lanes; ++l)
        {
          const Hit        &h    = *lane_hit[l];
          const Side       &side = lane_side[l];
          const std::size_t j    = side.j;
          const double      force[3]
            = {block.force[0][l], block.force[1][l], block.force[2][l]};
          const double beyond_spring[3] = {block.beyond_spring[0][l],
                                           block.beyond_spring[1][l],
                                           block.beyond_spring[2][l]};
          // The work of friction and damping (the force beyond the
          // spring's) is charged once the step's velocity update is known
          // (charge_work): on the slave's side by its owner, on the
          // segment's by the segment's rank.
          Applied &applied = records[n_applied++];
          std::copy_n(beyond_spring, 3, applied.beyond_spring);
          applied.particle = !side.is_node;
          if (side.is_node)
            applied.work_slave = side.local;
          else if (own.gathered)
            applied.work_slave = side.own_particle ? j - own.begin : none;
          else
            applied.work_slave = h.rank == here_rank ? j : none;
          // The part's sums, in hit order: the power of the force beyond
          // the spring's with the velocities before the update (on the
          // slave if this rank charges it), then the segment's side.
          const double *const vs = side.vs;
          if (applied.work_slave != none)
            pending += beyond_spring[0] * vs[0] + beyond_spring[1] * vs[1]
                       + beyond_spring[2] * vs[2];
          std::copy_n(force, 3, applied.force);

          // A particle is one hit's slave only: its force is written here.
          applied.slave_node = side.local;
          if (!side.is_node)
            for (unsigned int d = 0; d < 3; ++d)
              particle_force[3 * j + d] += force[d];
          applied.segment_here = h.rank == here_rank;
          if (!applied.segment_here)
            continue;
          // Element by element (std::copy_n from one record to another is
          // a call into the library, as they might overlap).
          for (unsigned int a = 0; a < 3; ++a)
          {
            applied.nodes[a]   = h.nodes[a];
            applied.weights[a] = h.weights[a];
          }
          // The segment's nodes' share by the weights, sum_a w_a F . v_a:
          // the force on the contact point's velocity.
          pending -= beyond_spring[0] * h.point_velocity[0]
                     + beyond_spring[1] * h.point_velocity[1]
                     + beyond_spring[2] * h.point_velocity[2];
          const double gap    = block.gap[l];
          const double spring = 0.5 * block.k[l] * gap;
          spring_energy += spring * gap;
          max_penetration = std::max(max_penetration, -gap);
          normal_force += side.is_node ? block.fn[l] : 0.0; // nodes only
        }
      }
      out.applied.resize(n_applied);
      out.pending         = pending;
      out.spring_energy   = spring_energy;
      out.max_penetration = max_penetration;
      out.normal_force    = normal_force;
    };
    if (n_ranks > 1)
    {
      find_hits(solid, cloud, previous_step, nullptr);
      nearest_hits_of_all_ranks(solid.communicator);
      constexpr std::size_t chunk   = chunk_size;
      const std::size_t     n_parts = n_chunks(hits.size());
      applied_parts.resize(n_parts);
      each_part(n_parts,
                [&](const std::size_t k)
                {
                  law_of_part(hits.data() + k * chunk,
                              std::min(hits.size(), (k + 1) * chunk)
                                - k * chunk,
                              applied_parts[k]);
                });
    }
    else
    {
      // On one rank the hits are this rank's: each chunk's law as soon as
      // they are found, on the same thread, while they are in its cache
      // (after a pass over all of them, the law had read them back from
      // memory, and on two threads half of them from the other core's
      // cache: it had been slower on two threads than on one). A chunk's
      // law writes the contact states of its own slaves only, which
      // find_hits() has read by then.
      applied_parts.resize(n_chunks(candidate_start.size() - 1));
      const ChunkHits law
        = [&](const std::size_t k, const std::vector<Hit> &part)
      { law_of_part(part.data(), part.size(), applied_parts[k]); };
      find_hits(solid, cloud, previous_step, &law);
    }
    for (const AppliedPart &part : applied_parts)
    {
      mine.spring_energy += part.spring_energy;
      mine.max_penetration
        = std::max(mine.max_penetration, part.max_penetration);
      mine.normal_force += part.normal_force;
    }
    // The forces on the nodes, in hit order, in one loop: a node's terms
    // are added in the same order on any number of threads. (Split by
    // ranges of the nodes over the threads, every thread had read every
    // record, which took as long as one loop, and the law's writes to the
    // records at the next step had waited on the other core's copies: 40
    // ms of the debris cloud's 300 steps on two threads, session 25.)
    double *const slave_f = solid.force.begin();
    for (const AppliedPart &part : applied_parts)
      for (const Applied &a : part.applied)
      {
        if (a.slave_node != none)
          for (unsigned int d = 0; d < 3; ++d)
            slave_f[3 * a.slave_node + d] += a.force[d];
        if (!a.segment_here)
          continue;
        // Read once: a store through f might alias the record for all the
        // compiler knows.
        const double force[3] = {a.force[0], a.force[1], a.force[2]};
        for (unsigned int n = 0; n < 3; ++n)
        {
          double *const node_force = f + 3 * a.nodes[n];
          const double  weight     = a.weights[n];
          for (unsigned int d = 0; d < 3; ++d)
            node_force[d] -= weight * force[d];
        }
      }
    ++contact_step; // the states written are the last step's now
    if (cloud)
    {
      cloud->surface_key    = std::move(particle_key);
      cloud->surface_offset = std::move(particle_offset);
      cloud->surface_gap    = std::move(particle_gap);
    }
    if (gathered)
      scatter_particle_results(*local_cloud);
    if (n_ranks > 1 && with_nodes && !refresh_valid)
      find_refresh_lists(solid.communicator);
    if (parallel_run)
    {
      reactions.compress(VectorOperation::add);
      for (unsigned int i = 0; i < 3 * solid.n_owned_nodes(); ++i)
        solid.force.local_element(i) += reactions.local_element(i);
    }
  }

  void
  SurfaceContact::charge_work(const SolidModel    &solid,
                              const ParticleCloud *cloud,
                              const double         dt)
  {
    // F . (v_{n-1/2} + v_{n+1/2}) / 2 dt: the leapfrog's own measure of
    // work, with the velocities every force of the step made, not this
    // force's alone. The particles' velocities are updated after this: from
    // their total force.
    // By the law's parts, on any thread, then summed in part order: the
    // same on any number of threads.
    constexpr auto      none = numbers::invalid_unsigned_int;
    const double *const v    = solid.velocity.begin();
    each_part(applied_parts.size(),
              [&](const std::size_t k)
              {
                AppliedPart &part  = applied_parts[k];
                double       after = 0;
                for (const Applied &w : part.applied)
                {
                  const double *const force = w.beyond_spring;
                  if (w.work_slave != none)
                    for (unsigned int d = 0; d < 3; ++d)
                    {
                      const std::size_t i = 3 * w.work_slave + d;
                      after += force[d]
                               * (w.particle ? cloud->velocity[i]
                                                 + dt * cloud->force[i]
                                                     / cloud->mass[w.work_slave]
                                             : v[i]);
                    }
                  if (w.segment_here)
                    for (unsigned int a = 0; a < 3; ++a)
                      after -= w.weights[a]
                               * (force[0] * v[3 * w.nodes[a]]
                                  + force[1] * v[3 * w.nodes[a] + 1]
                                  + force[2] * v[3 * w.nodes[a] + 2]);
                }
                part.after = after;
                part.applied.clear();
              });
    // Each part's power before the update is charged once (a step whose
    // search is skipped makes no parts).
    double before = 0, after = 0;
    for (AppliedPart &part : applied_parts)
    {
      before += part.pending;
      after += part.after;
      part.pending = 0;
    }
    mine.dissipated += 0.5 * (before + after) * dt;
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

  template <typename Archive, typename Self>
  void
  SurfaceContact::transfer(Archive &a, Self &self)
  {
    a("contact/report", self.mine);
    a("contact/searches", self.searches);
    a("contact/patches", self.patches);
    // The lists as they are: a patched list may differ from a new one in
    // the slaves it filtered by their normals, and the run goes on as if
    // never stopped.
    a("contact/built", self.built);
    a("contact/patched_since_build", self.patched_since_build);
    a("contact/built_nodes", self.built_nodes);
    a("contact/built_self", self.built_self);
    a("contact/built_one_pass", self.built_one_pass);
    a("contact/built_surface", self.built_surface);
    a("contact/built_cloud", self.built_cloud);
    a("contact/built_n_nodes", self.built_n_nodes);
    a("contact/skin", self.skin);
    a("contact/candidate_start", self.candidate_start);
    a("contact/candidates", self.candidates);
    a("contact/built_position", self.built_position);
    a("contact/slave_ids", self.slave_ids);
    a("contact/built_node_position", self.built_node_position);
    a("contact/built_keys", self.built_keys);
    a("contact/added", self.added);
    a("contact/segment_reach", self.segment_reach);
  }

  void
  SurfaceContact::save(CheckpointWriter &out) const
  {
    transfer(out, *this);
    // The nodes' states by field, as they were kept before they were
    // records (checkpoints of either layout read the same).
    std::vector<std::uint64_t> key(node_state.size());
    std::vector<double> offset(node_state.size()), gap(node_state.size());
    const SlaveView     last_step = slave_view(nullptr);
    for (unsigned int n = 0; n < node_state.size(); ++n)
    {
      const ContactState last = last_step.last_state_of_local(n);
      key[n]                  = last.key;
      offset[n]               = last.offset;
      gap[n]                  = last.gap;
    }
    out.put("contact/node_key", key);
    out.put("contact/node_offset", offset);
    out.put("contact/node_gap", gap);
    const bool has_grid = grid != nullptr;
    out.put("contact/has_grid", has_grid);
    if (has_grid)
      grid->save(out);
  }

  void
  SurfaceContact::load(CheckpointReader &in)
  {
    transfer(in, *this);
    std::vector<std::uint64_t> key;
    std::vector<double>        offset, gap;
    in.get("contact/node_key", key);
    in.get("contact/node_offset", offset);
    in.get("contact/node_gap", gap);
    AssertThrow(offset.size() == key.size() && gap.size() == key.size(),
                ExcMessage("the contact states of the checkpoint do not "
                           "match"));
    contact_step = 0;
    node_state.resize(key.size());
    for (std::size_t n = 0; n < key.size(); ++n)
      node_state[n] = ContactState{key[n], offset[n], gap[n], contact_step};
    refresh_valid = false;
    // The solid's motion bound starts again: the nodes are checked in full
    // once, and then the bound holds from what that found.
    motion_at_check       = -std::numeric_limits<double>::infinity();
    displacement_at_check = 0;
    // The listed frames are indexed again at the next step.
    frame_start.clear();
    candidate_frame.clear();
    listed_slots.clear();
    listed_rate.clear();
    listed_planes.clear();
    listed_duals.clear();
    listed_blocks.clear();
    bool has_grid = false;
    in.get("contact/has_grid", has_grid);
    grid.reset();
    if (has_grid)
    {
      auto g = std::make_shared<SegmentGrid>();
      g->load(in);
      grid = g;
    }
  }
} // namespace hyfrac
