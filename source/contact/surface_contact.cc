#include <algorithm>
#include <cmath>
#include <deal.II/base/mpi.h>
#include <deal.II/base/parallel.h>
#include <hyfrac/base/all_gather.h>
#include <hyfrac/base/checkpoint_archive.h>
#include <hyfrac/base/lanes.h>
#include <hyfrac/base/parallel_chunks.h>
#include <hyfrac/contact/boundary_surface.h>
#include <hyfrac/contact/candidate_lists.h>
#include <hyfrac/contact/contact_slaves.h>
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
    contact_slaves.initialize(solid);
    lists.initialize(solid, skin_factor);

    // Which body's nodes are the slaves of which body's segments: all of
    // them with two passes; with one, those of the body named first of a
    // pair.
    slave_side.assign(n_bodies * n_bodies, 1);
    if (one_pass)
      for (unsigned int p = 0; p < n_bodies; ++p)
        for (unsigned int q = 0; q < p; ++q)
          slave_side[p * n_bodies + q] = 0;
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
    constexpr auto            none            = numbers::invalid_unsigned_int;
    constexpr unsigned int    W               = lanes::n_lanes;
    const auto               &candidate_start = lists.start();
    const auto               &candidates      = lists.candidates();
    const auto               &segment_reach   = lists.segment_reach();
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
    const std::size_t   n_slaves = lists.start().size() - 1;
    const SlaveView     slaves   = contact_slaves.view(cloud);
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
    if (gathered)
      cloud = contact_slaves.gather_particles(solid.communicator, *local_cloud);
    else
      contact_slaves.use_own_particles();
    const bool        with_nodes  = nodes_are_slaves(surface);
    const std::size_t n_particles = cloud ? cloud->size() : 0;
    if (!with_nodes && n_particles == 0)
    {
      // The search is skipped entirely: one body that cannot touch
      // itself, no debris.
      contact_slaves.clear_nodes();
      lists.invalidate();
      contact_slaves.end_step(); // no node is in contact
      return;
    }
    if (with_nodes)
      contact_slaves.gather_nodes(solid, false);
    else
      contact_slaves.clear_nodes();
    // A build or a patch reads every segment's plane (the normals, the
    // filters); the narrow phase the listed segments' only.
    using Search                        = CandidateLists::Search;
    const CandidateLists::Pairing pairs = pairing(surface);
    const Search                  state
      = lists.state(solid, surface, cloud, contact_slaves, with_nodes, pairs);
    if (state != Search::current)
    {
      if (!contact_slaves.all_current())
        contact_slaves.gather_nodes(solid, true);
      lists.build(solid,
                  surface,
                  cloud,
                  contact_slaves,
                  with_nodes,
                  pairs,
                  state != Search::rebuild);
      index_listed(surface);
    }
    // After a patch for a changed surface or cloud, the motion on the new
    // indices (the patch listed the particles again, not the nodes).
    if (state == Search::patch
        && lists.moved_too_far(solid, cloud, contact_slaves)
             == CandidateLists::Motion::nodes)
    {
      lists.build(
        solid, surface, cloud, contact_slaves, with_nodes, pairs, false);
      index_listed(surface);
    }
    if (frame_start.size() != lists.start().size()) // after a restart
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
    const SlaveView    slave_records = contact_slaves.view(cloud);
    const OwnParticles own_particles
      = gathered ? OwnParticles{true,
                                contact_slaves.particle_begin(rank),
                                contact_slaves.particle_begin(rank + 1)}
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
      ContactState *const  states    = contact_slaves.states();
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
      applied_parts.resize(n_chunks(lists.start().size() - 1));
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
    contact_slaves.end_step(); // the states written are the last step's now
    if (cloud)
    {
      cloud->surface_key    = std::move(particle_key);
      cloud->surface_offset = std::move(particle_offset);
      cloud->surface_gap    = std::move(particle_gap);
    }
    if (gathered)
      contact_slaves.scatter_particle_results(*local_cloud);
    if (n_ranks > 1 && with_nodes && !contact_slaves.refresh_lists_valid())
      contact_slaves.find_refresh_lists(solid.communicator,
                                        lists.start().data());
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
  }

  void
  SurfaceContact::save(CheckpointWriter &out) const
  {
    transfer(out, *this);
    lists.save(out);
    contact_slaves.save(out);
  }

  void
  SurfaceContact::load(CheckpointReader &in)
  {
    transfer(in, *this);
    lists.load(in);
    contact_slaves.load(in);
    // The listed frames are indexed again at the next step.
    frame_start.clear();
    candidate_frame.clear();
    listed_slots.clear();
    listed_rate.clear();
    listed_planes.clear();
    listed_duals.clear();
    listed_blocks.clear();
  }
} // namespace hyfrac
