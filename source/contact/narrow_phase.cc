#include <algorithm>
#include <cmath>
#include <deal.II/base/parallel.h>
#include <hyfrac/base/all_gather.h>
#include <hyfrac/base/lanes.h>
#include <hyfrac/base/parallel_chunks.h>
#include <hyfrac/contact/boundary_surface.h>
#include <hyfrac/contact/narrow_phase.h>
#include <hyfrac/contact/segment_geometry.h>
#include <hyfrac/particles/particle_cloud.h>
#include <hyfrac/solid/solid_model.h>

namespace hyfrac
{
  using namespace dealii;
  using namespace chunks;
  using namespace segment_geometry;

  namespace
  {
    constexpr std::uint64_t no_segment = ParticleCloud::no_surface;

    /// How far ahead the narrow phase asks for the memory it reads through
    /// indices, which no hardware prefetcher can follow: the listed frames
    /// of the slave this many slaves on, and the node positions and the
    /// frames' lines of the segment blocks this many blocks on, so that
    /// they are in cache when their turn comes (the element kernel's sweep
    /// evicts them between steps). Eight is the best of 1, 2, 4, 8 and 16
    /// on the contact benchmark (doc/performance.md).
    constexpr unsigned int slaves_ahead = 8;
    constexpr unsigned int blocks_ahead = 8;
  } // namespace

  void
  NarrowPhase::update_frames(const SolidModel &solid)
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
    // level, each dual and its level (not each value extracted from its lane
    // and stored alone). What index() set (the reach, the key, the nodes) is
    // not written again. The arrays hold whole blocks.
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
  NarrowPhase::index(const BoundarySurface     &surface,
                     const CandidateLists      &lists,
                     const std::vector<double> &element_rate)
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
    Assert(!candidate_start.empty(), ExcInternalError());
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
  NarrowPhase::nearest_beside(const double      *x,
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

  HYFRAC_INLINE bool
  NarrowPhase::nearest_over(const double *const       p,
                            const unsigned int        first,
                            const unsigned int        last,
                            const ListedPlane *const  planes,
                            const ListedDual *const   duals,
                            const unsigned int *const frames,
                            Nearest                  &best,
                            bool                     &any_behind)
  {
    // No candidate over its triangle in a lane yet (a segment's key is four
    // times its element's index and its face, far below).
    constexpr long long no_lane_key = std::numeric_limits<long long>::max();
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
    // candidate by selects, without a branch per candidate: a slave
    // at a vertex of a pressed interface is behind and over four or
    // more triangles.
    using L                  = lanes::Lanes;
    using Keys               = lanes::Integers;
    constexpr unsigned int W = lanes::n_lanes;
    L lane_distance2 = lanes::splat<L>(std::numeric_limits<double>::max());
    // Each in its register (an array of lanes set to {} is zeroed
    // through the stack, a string store per slave).
    L lane_gap = lanes::splat<L>(0.0), lane_w0 = lane_gap, lane_wb = lane_gap,
      lane_wc     = lane_gap;
    Keys lane_key = lanes::splat_integer(no_lane_key);
    Keys lane_at  = lanes::splat_integer(0);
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
      using Index  = lanes::Integers;
      const L even = lanes::pair_load(&planes[s[0]].reach, &planes[s[2]].reach);
      const L odd  = lanes::pair_load(&planes[s[1]].reach, &planes[s[3]].reach);
      const L reach  = __builtin_shuffle(even, odd, Index{0, 4, 2, 6});
      const Keys key = reinterpret_cast<Keys>(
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
      // std::max(w, 0.0) lane by lane, -0 kept: the weights a scalar
      // narrow phase would give.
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
      return false;
    // The lanes' nearest (the smaller key between equally near ones;
    // no two lanes hold one segment, so it is one lane's), in every
    // lane after two rounds of swaps: neighbours, then halves, without
    // a branch per lane (which would be mispredicted as often as
    // taken).
    for (const Keys swap : {Keys{1, 0, 3, 2}, Keys{2, 3, 0, 1}})
    {
      const L    other_distance2 = __builtin_shuffle(lane_distance2, swap);
      const Keys other_key       = __builtin_shuffle(lane_key, swap);
      const auto take
        = (other_distance2 < lane_distance2)
          | ((other_distance2 == lane_distance2) & (other_key < lane_key));
      lane_distance2 = take ? other_distance2 : lane_distance2;
      lane_key       = take ? other_key : lane_key;
      lane_at        = take ? __builtin_shuffle(lane_at, swap) : lane_at;
      lane_gap       = take ? __builtin_shuffle(lane_gap, swap) : lane_gap;
      lane_w0        = take ? __builtin_shuffle(lane_w0, swap) : lane_w0;
      lane_wb        = take ? __builtin_shuffle(lane_wb, swap) : lane_wb;
      lane_wc        = take ? __builtin_shuffle(lane_wc, swap) : lane_wc;
    }
    const bool inside = lane_key[0] != no_lane_key; // weights to be normalised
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
    return inside;
  }

  HYFRAC_INLINE void
  NarrowPhase::complete_hits(std::vector<Hit>          &out,
                             const ContactSlaves::View &slaves,
                             const double *const        v,
                             const double *const        m,
                             const double *const        rates,
                             const double               previous_step)
  {
    // The contact points' masses and velocities, the segments' element
    // rates, and where the slaves were against their planes, in a loop
    // of their own: the masses and rates are cold at every step (the
    // element kernel's sweep has passed since), and here many of their
    // reads are in flight at once, where inside a slave's long search
    // each would stall it.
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
      const ContactSlaves::ContactState last = slaves.last_state(i);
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
      // a new one at every step, and making the plane of the previous
      // positions exactly for each would cost more than all the rest of
      // a hit.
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
  }

  void
  NarrowPhase::find_hits(const SolidModel          &solid,
                         const ContactSlaves::View &slaves,
                         const double               previous_step,
                         const ChunkHits           *found)
  {
    const double *const x = solid.position.begin();
    const double *const v = solid.velocity.begin();
    const double *const m = solid.mass.begin();
    Assert(!frame_start.empty(), ExcMessage("find_hits() before index()"));
    const std::size_t n_slaves = frame_start.size() - 1;
    // Read through these, not the members: a store into a hit might alias
    // a vector's own pointers for all the compiler knows, which reloaded
    // them at every candidate.
    const ListedPlane *const  planes = listed_planes.data();
    const ListedDual *const   duals  = listed_duals.data();
    const double *const       rates  = listed_rate.data();
    const unsigned int *const frames = candidate_frame.data();
    const unsigned int *const starts = frame_start.data();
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
          best.distance2        = std::numeric_limits<double>::max();
          best.key              = no_segment;
          best.at               = 0;
          bool       any_behind = false;
          const bool inside     = nearest_over(p,
                                           starts[i],
                                           starts[i + 1],
                                           planes,
                                           duals,
                                           frames,
                                           best,
                                           any_behind);
          if (!any_behind) // in front of every plane
            continue;
          // Behind some plane, over no triangle: beside one, or none.
          if (!inside)
          {
            nearest_beside(x, p, starts[i], starts[i + 1], best);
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
          // Each field set once, element by element: a value-initialised
          // record would be zeroed first, and std::copy_n would copy the
          // normal and nodes by calls into the library (the lists might
          // alias the hits for all the compiler knows).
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
        complete_hits(out, slaves, v, m, rates, previous_step);
        if (found)
          (*found)(begin / chunk_size, out);
      },
      parts);
  }

  void
  NarrowPhase::nearest_hits_of_all_ranks(const MPI_Comm communicator)
  {
    join(parts, own_hits);
    all_gather_records(communicator, own_hits, gathered_hits);
    // Each rank's hits come in slave order (one per slave at most): the
    // gathered list is a few sorted runs, merged here in linear time rather
    // than sorted.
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
    merged_hits.clear();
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
      if (merged_hits.empty() || merged_hits.back().slave != h.slave)
        merged_hits.push_back(h);
    }
  }

  void
  NarrowPhase::clear()
  {
    frame_start.clear();
    candidate_frame.clear();
    listed_slots.clear();
    listed_rate.clear();
    listed_planes.clear();
    listed_duals.clear();
    listed_blocks.clear();
  }
} // namespace hyfrac
