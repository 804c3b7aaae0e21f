#include <algorithm>
#include <cmath>
#include <deal.II/base/mpi.h>
#include <deal.II/base/parallel.h>
#include <hyfrac/base/all_gather.h>
#include <hyfrac/base/checkpoint_archive.h>
#include <hyfrac/base/lanes.h>
#include <hyfrac/base/parallel_chunks.h>
#include <hyfrac/base/statistics.h>
#include <hyfrac/boundary/ground.h>
#include <hyfrac/contact/boundary_surface.h>
#include <hyfrac/contact/candidate_lists.h>
#include <hyfrac/contact/contact_forces.h>
#include <hyfrac/contact/contact_law.h>
#include <hyfrac/contact/contact_slaves.h>
#include <hyfrac/contact/narrow_phase.h>
#include <hyfrac/contact/segment_grid.h>
#include <hyfrac/contact/surface_contact.h>
#include <hyfrac/material/material_model.h>
#include <hyfrac/particles/particle_cloud.h>
#include <hyfrac/solid/solid_model.h>

namespace hyfrac
{
  using namespace dealii;

  namespace
  {
    constexpr std::uint64_t no_segment = ParticleCloud::no_surface;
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
      "Normal law",
      "penalty",
      Patterns::Selection("penalty|constraint"),
      "The normal force between surfaces. 'penalty': the spring k = kappa "
      "mu / dt_e^2 (Penalty factor) with the dashpot of the Restitution "
      "coefficient; soft, it needs a depth that grows with the pressure, "
      "cells deep at the shock pressures of impacts above about 1 km/s. "
      "'constraint': the force that takes out the Constraint factor of the "
      "depth the slave would reach by the end of the step (a stiff, damped "
      "spring c mu / dt^2 on that depth): a few micrometres at 50 GPa; "
      "perfectly plastic at first touch, no stored energy (its work is "
      "booked as dissipated), the restitution ignored (doc/contact.md).");
    prm.declare_entry(
      "Constraint factor",
      "0.8",
      Patterns::Double(0, 1),
      "With Normal law = constraint: the fraction of the depth at the end "
      "of the step that the contacts of a slave take out in one step, "
      "shared by the two passes (each node contact takes half of it; a "
      "particle's, which has one pass, all of it). 1 would remove the "
      "depth exactly for one contact alone, and overshoots where "
      "contacts share nodes (dimensionless, at most 1).");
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
    prm.declare_entry(
      "Allow initial penetration",
      "false",
      Patterns::Bool(),
      "Whether a body may start with a boundary node inside another body "
      "deeper than a thousandth of the smallest element altitude (the "
      "contact then ignores that depth, and the bodies stay overlapped; "
      "otherwise the run refuses to start, naming the bodies).");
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
    penalty_factor                 = prm.get_double("Penalty factor");
    const bool   constrained       = prm.get("Normal law") == "constraint";
    const double constraint_factor = prm.get_double("Constraint factor");
    if (constrained && !(constraint_factor > 0))
      file.error({"Contact"},
                 "Constraint factor",
                 "must be positive with Normal law = constraint");
    // Node slaves meet in both passes (the pieces of a body always): each
    // contact takes half.
    body_law.constraint = constrained ? 0.5 * constraint_factor : 0.0;
    if (!(penalty_factor > 0))
      file.error({"Contact"}, "Penalty factor", "must be positive");
    const std::string self    = prm.get("Self contact");
    self_contact              = self == "auto"     ? SelfContact::automatic
                                : self == "always" ? SelfContact::always
                                                   : SelfContact::never;
    skin_factor               = prm.get_double("Search skin");
    one_pass                  = prm.get("Passes") == "one";
    allow_initial_penetration = prm.get_bool("Allow initial penetration");
    prm.leave_subsection();

    prm.enter_subsection("Debris");
    debris_law.friction      = prm.get_double("Surface friction coefficient");
    debris_law.damping_ratio = restitution_damping_ratio(
      prm.get_double("Surface restitution coefficient"));
    debris_law.constraint = constrained ? constraint_factor : 0.0;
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
    narrow.initialize(rank, n_ranks);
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

  namespace
  {
    using Hit                   = NarrowPhase::Hit;
    using SlaveView             = ContactSlaves::View;
    using ContactState          = ContactSlaves::ContactState;
    using L                     = lanes::Lanes;
    constexpr unsigned int W    = lanes::n_lanes;
    constexpr auto         none = numbers::invalid_unsigned_int;

    /// Of a gathered cloud, this rank's part [begin, end).
    struct OwnParticles
    {
      bool        gathered;
      std::size_t begin, end;
    };

    /// The slave's side of a hit, and whether this rank applies its force:
    /// it holds the slave (a copy of a replicated cloud's particle counts)
    /// or the segment; other ranks' slaves without candidates here may have
    /// stale records. On one rank read from the compact index, not the
    /// slave's record.
    struct Side
    {
      bool          is_node;
      std::size_t   j; ///< the particle, if not a node
      unsigned int  local;
      bool          own_particle; ///< of this rank's part of a gathered cloud
      bool          here;
      const double *vs;
    };

    /// Written field by field into its lane's record, where the law reads
    /// it: a Side made on the stack and copied there would be loaded as one
    /// vector right after its narrow stores, a load that waits for them and
    /// every older store to drain (store forwarding).
    HYFRAC_INLINE void
    set_side(const SlaveView    &slaves,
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
    }

    /// What the law of a step's contacts reads and writes besides the hits:
    /// copied into the locals of each part, so that a store into a record
    /// does not make the compiler load every pointer again.
    struct LawInputs
    {
      SlaveView      slaves;
      OwnParticles   own;
      unsigned int   rank;
      double         kappa, root_kappa, inverse_dt, inverse_step;
      ContactLaw     node_law, particle_law;
      ContactState  *states;
      std::uint64_t *pressed_at;
      std::uint64_t *particle_key;
      double        *particle_offset, *particle_gap, *particle_force;
      float         *particle_normal;
    };

    /// What the law of four pressed contacts gives, lane l one contact.
    struct alignas(32) LawBlock
    {
      double gap[4];      ///< the penalty's, < 0
      double force[3][4]; ///< on the slave
      double beyond_spring[3][4];
      double fn[4]; ///< normal force
      double k[4];  ///< spring
    };

    /// Up to four pressed contacts of a part, from hit @p n on, into the
    /// lanes (returns how many, @p n moved past them): each hit's contact
    /// state is written on the way (a slave node's by the rank that owns
    /// it, a particle's in the step's particle states), and a hit that is
    /// not pressed (the penalty ignores its depth) leaves its lane to the
    /// next. A slave's hits are in one part: any part may write their
    /// states (its hits read the last ones in find_hits(), before the
    /// part's law, and no other reads them).
    HYFRAC_INLINE unsigned int
    take_pressed(const LawInputs  &in,
                 const Hit *const  first,
                 const std::size_t n_hits,
                 std::size_t      &n,
                 const Hit *(&lane_hit)[W],
                 const double *(&lane_vs)[W],
                 const ContactLaw *(&lane_law)[W],
                 Side (&lane_side)[W])
    {
      const std::uint64_t written = in.slaves.step + 1;
      unsigned int        n_lanes = 0;
      for (; n < n_hits && n_lanes < W; ++n)
      {
        const Hit &h    = first[n];
        Side      &side = lane_side[n_lanes];
        set_side(in.slaves, in.own, h, side);
        if (!side.here && h.rank != in.rank)
          continue;
        const std::size_t j      = side.j;
        const double      offset = h.offset;
        const double      gap    = h.gap - offset;
        const unsigned    t      = h.touch;
        if (side.is_node)
        {
          if (side.local != none)
          {
            // Field by field: an aggregate built on the stack and copied
            // would stall on store forwarding. The last touch clears the
            // slots after it.
            ContactState &state = in.states[side.local];
            state.key[t]        = h.key;
            state.offset[t]     = offset;
            state.gap[t]        = std::min(gap, 0.0);
            for (unsigned int d = 0; d < 3; ++d)
              state.normal[t][d] = h.normal[d];
            if (t + 1u == h.n_touches)
              for (unsigned int c = t + 1; c < ContactSlaves::max_touches; ++c)
                state.key[c] = no_segment;
            state.step = written;
            if (gap < 0)
              in.pressed_at[side.local] = written;
          }
        }
        else
        {
          const std::size_t at   = ContactSlaves::max_touches * j + t;
          in.particle_key[at]    = h.key;
          in.particle_offset[at] = offset;
          in.particle_gap[at]    = std::min(gap, 0.0);
          for (unsigned int d = 0; d < 3; ++d)
            in.particle_normal[3 * at + d] = h.normal[d];
        }
        if (gap >= 0)
          continue;
        const unsigned int l = n_lanes++;
        lane_hit[l]          = &h;
        lane_vs[l]           = side.vs;
        lane_law[l]          = side.is_node ? &in.node_law : &in.particle_law;
      }
      return n_lanes;
    }

    /// The law of the four contacts in the lanes into @p block. Each input
    /// goes into its lanes straight from the records, with the same
    /// arithmetic lane by lane as one contact alone (not written lane by
    /// lane into a block and read back at once as vectors, a read that can
    /// wait on store forwarding).
    HYFRAC_INLINE void
    law_of_lanes(const LawInputs &in,
                 const Hit *const (&lane_hit)[W],
                 const double *const (&lane_vs)[W],
                 const ContactLaw *const (&lane_law)[W],
                 const bool (&lane_particle)[W],
                 LawBlock &block)
    {
      const auto put
        = [](const L y, double(&x)[W]) { __builtin_memcpy(x, &y, sizeof(L)); };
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
      const L constraint
        = gather([&](const unsigned int l) { return lane_law[l]->constraint; });
      const L particle = gather([&](const unsigned int l)
                                { return lane_particle[l] ? 1.0 : 0.0; });
      L       v_rel[3], normal[3];
      for (unsigned int d = 0; d < 3; ++d)
      {
        v_rel[d] = gather([&](const unsigned int l) { return lane_vs[l][d]; })
                   - gather([&](const unsigned int l)
                            { return lane_hit[l]->point_velocity[d]; });
        normal[d] = gather([&](const unsigned int l)
                           { return lane_hit[l]->normal[d]; });
      }
      const ContactLaw::Result<L> law = ContactLaw::apply(in.kappa,
                                                          in.root_kappa,
                                                          in.inverse_dt,
                                                          in.inverse_step,
                                                          mu,
                                                          rate,
                                                          gap,
                                                          normal,
                                                          v_rel,
                                                          damping,
                                                          friction,
                                                          constraint,
                                                          particle);
      for (unsigned int d = 0; d < 3; ++d)
      {
        put(law.force[d], block.force[d]);
        put(law.beyond_spring[d], block.beyond_spring[d]);
      }
      put(law.normal_force, block.fn);
      put(law.stiffness, block.k);
      put(gap, block.gap);
    }

    /// The part's sums so far, in registers: a store into a record might
    /// alias them for all the compiler knows.
    struct PartSums
    {
      double pending = 0, spring_energy = 0, max_penetration = 0,
             normal_force = 0;
    };

    /// Lane @p l's contact recorded for the booking, its particle's force
    /// added to (a particle may be the slave of up to max_touches hits of
    /// the part), and its terms added to
    /// the part's sums in hit order: the power of the force beyond the
    /// spring's with the velocities before the update (on the slave if this
    /// rank charges it, then the segment's side), the spring's energy, the
    /// depth, and the normal force between bodies (slave nodes only). The
    /// work of friction and damping is charged once the step's velocity
    /// update is known (ContactForces::charge_work()): on the slave's side
    /// by its owner, on the segment's by the segment's rank.
    HYFRAC_INLINE void
    record_lane(const LawInputs                    &in,
                const unsigned int                  l,
                const Hit                          &h,
                const Side                         &side,
                const LawBlock                     &block,
                ContactForces::Applied             &applied,
                std::vector<ContactForces::Spring> &springs,
                PartSums                           &sums)
    {
      const std::size_t   j   = side.j;
      const OwnParticles &own = in.own;
      const double        force[3]
        = {block.force[0][l], block.force[1][l], block.force[2][l]};
      const double beyond_spring[3] = {block.beyond_spring[0][l],
                                       block.beyond_spring[1][l],
                                       block.beyond_spring[2][l]};
      std::copy_n(beyond_spring, 3, applied.beyond_spring);
      applied.particle = !side.is_node;
      if (side.is_node)
        applied.work_slave = side.local;
      else if (own.gathered)
        applied.work_slave = side.own_particle ? j - own.begin : none;
      else
        applied.work_slave = h.rank == in.rank ? j : none;
      const double *const vs = side.vs;
      if (applied.work_slave != none)
        sums.pending += beyond_spring[0] * vs[0] + beyond_spring[1] * vs[1]
                        + beyond_spring[2] * vs[2];
      std::copy_n(force, 3, applied.force);

      applied.slave_node   = side.local;
      applied.normal_force = block.fn[l];
      applied.gap          = block.gap[l];
      if (!side.is_node)
        for (unsigned int d = 0; d < 3; ++d)
          in.particle_force[3 * j + d] += force[d];
      applied.segment_here = h.rank == in.rank;
      if (!applied.segment_here)
        return;
      // Element by element (std::copy_n from one record to another is a
      // call into the library, as they might overlap).
      for (unsigned int a = 0; a < 3; ++a)
      {
        applied.nodes[a]   = h.nodes[a];
        applied.weights[a] = h.weights[a];
      }
      // The segment's nodes' share by the weights, sum_a w_a F . v_a: the
      // force on the contact point's velocity.
      sums.pending -= beyond_spring[0] * h.point_velocity[0]
                      + beyond_spring[1] * h.point_velocity[1]
                      + beyond_spring[2] * h.point_velocity[2];
      const double gap    = block.gap[l];
      const double spring = 0.5 * block.k[l] * gap;
      sums.spring_energy += spring * gap;
      springs.push_back(
        {h.key,
         side.is_node ? in.slaves.global(h.slave) : ~std::uint64_t(0),
         spring * gap});
      sums.max_penetration = std::max(sums.max_penetration, -gap);
      sums.normal_force += side.is_node ? block.fn[l] : 0.0; // nodes only
    }

    /// A part's hits in order: each contact's state and gap; the law of the
    /// pressed ones four at a time, in vector lanes (its divisions and root
    /// are most of a contact's cost), as soon as four are gathered; then
    /// their records and the sums, in hit order. The four are kept on the
    /// stack, where they stay in cache.
    void
    law_of_part(const LawInputs     &inputs,
                const Hit *const     first,
                const std::size_t    n_hits,
                ContactForces::Part &out)
    {
      const LawInputs in = inputs;
      out.applied.resize(n_hits);
      out.springs.clear();
      ContactForces::Applied *const records   = out.applied.data();
      std::size_t                   n_applied = 0;
      PartSums                      sums;
      LawBlock                      block;
      // Past the last contact, the lanes hold a unit mass at rest.
      Hit rest{};
      rest.reduced_mass                  = 1;
      static constexpr double at_rest[3] = {0, 0, 0};
      const ContactLaw        no_law{};
      const Hit              *lane_hit[W];
      const double           *lane_vs[W];
      const ContactLaw       *lane_law[W];
      Side                    lane_side[W];
      std::size_t             n = 0;
      while (true)
      {
        const unsigned int n_lanes = take_pressed(
          in, first, n_hits, n, lane_hit, lane_vs, lane_law, lane_side);
        if (n_lanes == 0)
          break;
        for (unsigned int l = n_lanes; l < W; ++l)
        {
          lane_hit[l] = &rest;
          lane_vs[l]  = at_rest;
          lane_law[l] = &no_law;
        }
        bool lane_particle[W];
        for (unsigned int l = 0; l < W; ++l)
          lane_particle[l] = l < n_lanes && !lane_side[l].is_node;
        law_of_lanes(in, lane_hit, lane_vs, lane_law, lane_particle, block);
        for (unsigned int l = 0; l < n_lanes; ++l)
          record_lane(in,
                      l,
                      *lane_hit[l],
                      lane_side[l],
                      block,
                      records[n_applied++],
                      out.springs,
                      sums);
      }
      out.applied.resize(n_applied);
      out.pending         = sums.pending;
      out.spring_energy   = sums.spring_energy;
      out.max_penetration = sums.max_penetration;
      out.normal_force    = sums.normal_force;
    }
    /// This step's hits and their law into the parts of @p forces: on one
    /// rank each chunk's as soon as @p narrow has found it; under MPI
    /// after the ranks' hits are merged.
    void
    find_hits_and_apply_law(NarrowPhase      &narrow,
                            ContactForces    &forces,
                            const std::size_t n_slaves,
                            const bool        parallel_run,
                            const SolidModel &solid,
                            const SlaveView  &slaves,
                            const LawInputs  &inputs,
                            const double      previous_step)
    {
      // Each contact's law on any thread, by parts of the hits.
      if (parallel_run)
      {
        narrow.find_hits(solid, slaves, previous_step, nullptr);
        narrow.nearest_hits_of_all_ranks(solid.communicator);
        const std::vector<Hit> &hits = narrow.hits();
        // Parts of about chunk_size hits, each slave's hits in one part
        // (the law writes their states together).
        std::vector<std::size_t> bounds{0};
        while (bounds.back() < hits.size())
        {
          std::size_t next = std::min(hits.size(), bounds.back() + chunk_size);
          while (next < hits.size() && hits[next].touch != 0)
            ++next;
          bounds.push_back(next);
        }
        const std::size_t                 n_parts = bounds.size() - 1;
        std::vector<ContactForces::Part> &parts   = forces.parts(n_parts);
        each_part(n_parts,
                  [&](const std::size_t k)
                  {
                    law_of_part(inputs,
                                hits.data() + bounds[k],
                                bounds[k + 1] - bounds[k],
                                parts[k]);
                  });
      }
      else
      {
        // On one rank the hits are this rank's: each chunk's law as soon as
        // they are found, on the same thread, while they are in its cache (a
        // pass over all of them first would read them back from memory, on
        // two threads half of them from the other core's cache). A chunk's
        // law writes the contact states of its own slaves only, which
        // find_hits() has read by then.
        std::vector<ContactForces::Part> &parts
          = forces.parts(n_chunks(n_slaves));
        const NarrowPhase::ChunkHits law
          = [&](const std::size_t k, const std::vector<Hit> &part)
        { law_of_part(inputs, part.data(), part.size(), parts[k]); };
        narrow.find_hits(solid, slaves, previous_step, &law);
      }
    }
  } // namespace

  void
  SurfaceContact::add_forces(SolidModel            &solid,
                             const BoundarySurface &surface,
                             ParticleCloud         *local_cloud,
                             const bool             cloud_is_distributed,
                             const double           previous_step,
                             const double           dt,
                             const double           stable_step)
  {
    forces.start_step();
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
    update_candidates(solid, surface, cloud, with_nodes);
    narrow.update_frames(solid);

    // Under MPI the segments' forces go to a vector of their own, summed
    // over the ranks at the end.
    const bool         parallel_run = n_ranks > 1;
    SolidModel::Vector reactions;
    if (parallel_run)
      reactions.reinit(solid.force);
    double *const f = parallel_run ? reactions.begin() : solid.force.begin();
    // The particles' contact states this step (none if not in contact).
    constexpr unsigned int     K = ContactSlaves::max_touches;
    std::vector<std::uint64_t> particle_key(K * n_particles, no_segment);
    std::vector<double>        particle_offset(K * n_particles, 0.0),
      particle_gap(K * n_particles, 0.0);
    std::vector<float> particle_normal(3 * K * n_particles, 0.0f);
    const SlaveView    slaves = contact_slaves.view(cloud);
    const LawInputs    inputs{
      slaves,
      gathered ? OwnParticles{true,
                              contact_slaves.particle_begin(rank),
                              contact_slaves.particle_begin(rank + 1)}
                  : OwnParticles{false, 0, 0},
      rank,
      penalty_factor,
      std::sqrt(penalty_factor),
      1 / dt,
      1 / stable_step,
      body_law,
      debris_law,
      contact_slaves.states(),
      contact_slaves.pressed_stamps(),
      particle_key.data(),
      particle_offset.data(),
      particle_gap.data(),
      cloud ? cloud->force.data() : nullptr,
      particle_normal.data()};
    find_hits_and_apply_law(narrow,
                            forces,
                            lists.start().size() - 1,
                            parallel_run,
                            solid,
                            slaves,
                            inputs,
                            previous_step);
    // What two contacts may share (the forces on nodes, which may be one's
    // slave and another's segment node) and the sums, in hit order, exactly
    // as one loop over the hits would make them.
    forces.book(solid.force.begin(), f);
    contact_slaves.end_step(); // the states written are the last step's now
    if (cloud)
    {
      cloud->surface_key    = std::move(particle_key);
      cloud->surface_offset = std::move(particle_offset);
      cloud->surface_gap    = std::move(particle_gap);
      cloud->surface_normal = std::move(particle_normal);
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

  double
  SurfaceContact::release_springs(
    const SolidModel                        &solid,
    const std::vector<unsigned int>         &failed_cells,
    const std::vector<ParticleCloud::Birth> &births,
    ParticleCloud                           *cloud)
  {
    constexpr unsigned int K      = ContactSlaves::max_touches;
    const auto             failed = [&](const std::uint64_t key)
    {
      return key != no_segment
             && std::binary_search(failed_cells.begin(),
                                   failed_cells.end(),
                                   key / 4);
    };
    ContactSlaves::ContactState *const states = contact_slaves.states();
    for (unsigned int n = 0; n < solid.n_owned_nodes(); ++n)
      for (unsigned int c = 0; c < K; ++c)
        if (failed(states[n].key[c]))
          states[n].gap[c] = 0;
    if (cloud)
      for (std::size_t i = 0; i < K * cloud->size(); ++i)
        if (failed(cloud->surface_key[i]))
          cloud->surface_gap[i] = 0;
    // Both lists are the same on every rank (the failures and births are
    // gathered), and each spring is on its segment's rank only: booked once.
    std::vector<std::uint64_t> left;
    for (const ParticleCloud::Birth &b : births)
      left.push_back(b.id);
    std::sort(left.begin(), left.end());
    const double mine = forces.spring_energy_where(
      [&](const std::uint64_t key, const std::uint64_t slave)
      {
        return std::binary_search(failed_cells.begin(),
                                  failed_cells.end(),
                                  key / 4)
               || std::binary_search(left.begin(), left.end(), slave);
      });
    return Utilities::MPI::sum(mine, solid.communicator);
  }

  void
  SurfaceContact::update_candidates(const SolidModel      &solid,
                                    const BoundarySurface &surface,
                                    const ParticleCloud   *cloud,
                                    const bool             with_nodes)
  {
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
      narrow.index(surface, lists, element_rate, solid.element_body);
    }
    // After a patch for a changed surface or cloud, the motion on the new
    // indices (the patch listed the particles again, not the nodes).
    if (state == Search::patch
        && lists.moved_too_far(solid, cloud, contact_slaves)
             == CandidateLists::Motion::nodes)
    {
      lists.build(
        solid, surface, cloud, contact_slaves, with_nodes, pairs, false);
      narrow.index(surface, lists, element_rate, solid.element_body);
    }
    if (!narrow.indexed_for(lists)) // after a restart
      narrow.index(surface, lists, element_rate, solid.element_body);
  }

  void
  SurfaceContact::save(CheckpointWriter &out) const
  {
    forces.save(out);
    lists.save(out);
    contact_slaves.save(out);
  }

  void
  SurfaceContact::load(CheckpointReader &in)
  {
    forces.load(in);
    lists.load(in);
    contact_slaves.load(in);
    // The listed frames are indexed again at the next step.
    narrow.clear();
  }

  void
  SurfaceContact::add_nodal_contact(double *const normal_force,
                                    double *const gap) const
  {
    constexpr auto none = numbers::invalid_unsigned_int;
    for (const ContactForces::Part &part : forces.step_parts())
      for (const ContactForces::Applied &a : part.applied)
      {
        if (!a.particle && a.slave_node != none)
        {
          normal_force[3 * a.slave_node] += a.normal_force;
          gap[3 * a.slave_node] = std::min(gap[3 * a.slave_node], a.gap);
        }
        // The reaction on the segment's nodes, by the weights.
        if (a.segment_here)
          for (unsigned int n = 0; n < 3; ++n)
          {
            normal_force[3 * a.nodes[n]] += a.weights[n] * a.normal_force;
            gap[3 * a.nodes[n]] = std::min(gap[3 * a.nodes[n]], a.gap);
          }
      }
  }

  void
  SurfaceContact::add_statistics(Statistics    &stats,
                                 const MPI_Comm communicator) const
  {
    const Report r = report(communicator);
    stats.add("surface contact force (N)", r.normal_force);
    // Part of the ledger's friction work: the rest is the ground's.
    stats.add("surface contact friction work (J)", r.dissipated);
  }
} // namespace hyfrac
