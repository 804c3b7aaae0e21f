#ifndef hyfrac_contact_contact_slaves_h
#define hyfrac_contact_contact_slaves_h

#include <cstdint>
#include <deal.II/base/exceptions.h>
#include <deal.II/base/types.h>
#include <hyfrac/base/uninitialized_vector.h>
#include <memory>
#include <mpi.h>
#include <vector>

namespace hyfrac
{
  class CheckpointWriter;
  class CheckpointReader;
  class SolidModel;
  struct ParticleCloud;

  /**
   * The slave points of a contact step and the state each carries from
   * step to step: the surface nodes of every body (slaves 0 .. n_nodes()),
   * then the debris particles. The first phase of SurfaceContact.
   *
   * Under MPI every rank holds a record of every rank's surface nodes, in
   * rank order, and, for a distributed cloud, a copy of every rank's
   * particles (gather_particles()): each rank tests every slave against
   * its own segments. A full gather (an all-gather) refreshes every
   * record; between list builds only this rank's own slaves and those it
   * listed candidates for are refreshed, by point-to-point messages from
   * their owners (the refresh lists): no other slave can touch a segment of
   * this rank before the next build, and their records are left stale
   * (all_current() says which). On one rank the records hold only who the
   * slaves are; positions, velocities and masses are read in place from
   * the solid.
   *
   * A node's contact state (for each surface it touched: the segment, the
   * depth its penalty ignores, its penalty's gap) is owned here, one record
   * per owned node,
   * stamped with the step that wrote it: a record the last step did not
   * write means no contact, so nodes that left contact need no pass to be
   * cleared. A particle's state lives in the ParticleCloud.
   */
  class ContactSlaves
  {
  public:
    /// At most this many surfaces act on one slave at once: a corner of
    /// three faces (NarrowPhase says which).
    static constexpr unsigned int max_touches = 3;

    /// What a slave touched at the last step, touch by touch in the
    /// narrow phase's order: the segment (or none; the touches in use come
    /// first), the depth the penalty ignored, the penalty's gap and the
    /// segment's normal.
    struct Touches
    {
      std::uint64_t key[max_touches]
        = {~std::uint64_t(0), ~std::uint64_t(0), ~std::uint64_t(0)};
      double offset[max_touches] = {0, 0, 0};
      double gap[max_touches]    = {0, 0, 0};
      /// The segment's unit normal (which a new segment must share to go
      /// on from the touch's gap: NarrowPhase).
      float normal[max_touches][3] = {};
    };

    /// A surface node of some rank as every rank sees it this step.
    struct NodeSlave
    {
      std::uint64_t global;
      Touches       last; ///< the contacts of the last step
      double        x[3];
      double        v[3];
      double        mass;
      unsigned int  body;
      unsigned int  rank;
      unsigned int  local; ///< on its rank
    };

    /// A node's touches and the step that wrote them (the steps ended by
    /// its end).
    struct ContactState : Touches
    {
      std::uint64_t step = 0;
    };

    /// Where slave i's position, velocity, mass and last contact state are
    /// read this step: the nodes first, then the particles. A plain copy of
    /// pointers for the hot loops to keep in their locals (read through a
    /// member, each pointer would be loaded again after every store the
    /// compiler cannot tell apart from it).
    struct View
    {
      const NodeSlave     *records;
      std::size_t          n_nodes;
      std::size_t          n_particles;
      bool                 in_place;
      const unsigned int  *recorded;
      const std::uint64_t *recorded_global;          ///< in place
      const double        *node_x, *node_v, *node_m; ///< in place
      const ContactState  *states;                   ///< in place
      /// Per owned node: the step after which it may have been pressed
      /// into a segment (a touch with a gap below 0), a hint the states
      /// confirm.
      const std::uint64_t *pressed_at; ///< in place
      std::uint64_t        step;       ///< steps ended
      unsigned int         rank;
      const double        *particle_x, *particle_v, *particle_m, *particle_r;
      /// max_touches per particle
      const std::uint64_t *particle_key;
      const double        *particle_offset, *particle_gap;
      const float         *particle_normal; ///< 3 per touch

      bool
      is_node(const std::size_t i) const
      {
        return i < n_nodes;
      }
      const double *
      position(const std::size_t i) const
      {
        AssertIndexRange(i, n_nodes + n_particles);
        if (!is_node(i))
          return particle_x + 3 * (i - n_nodes);
        return in_place ? node_x + 3 * recorded[i] : records[i].x;
      }
      const double *
      velocity(const std::size_t i) const
      {
        AssertIndexRange(i, n_nodes + n_particles);
        if (!is_node(i))
          return particle_v + 3 * (i - n_nodes);
        return in_place ? node_v + 3 * recorded[i] : records[i].v;
      }
      double
      mass(const std::size_t i) const
      {
        AssertIndexRange(i, n_nodes + n_particles);
        if (!is_node(i))
          return particle_m[i - n_nodes];
        return in_place ? node_m[3 * recorded[i]] : records[i].mass;
      }
      /// The slave's radius: a particle's, 0 for a node (a point).
      double
      radius(const std::size_t i) const
      {
        AssertIndexRange(i, n_nodes + n_particles);
        return is_node(i) ? 0.0 : particle_r[i - n_nodes];
      }
      /// Slave node i's global index (from a compact array on one rank:
      /// its record would be a cache line of its own).
      std::uint64_t
      global(const std::size_t i) const
      {
        Assert(is_node(i), dealii::ExcInternalError());
        return in_place ? recorded_global[i] : records[i].global;
      }
      /// Slave node i's local index if this rank owns it, else
      /// numbers::invalid_unsigned_int.
      unsigned int
      owned_local(const std::size_t i) const
      {
        Assert(is_node(i), dealii::ExcInternalError());
        if (in_place)
          return recorded[i];
        return records[i].rank == rank ? records[i].local
                                       : dealii::numbers::invalid_unsigned_int;
      }
      /// The touches the last step left slave i with.
      Touches
      last_state(const std::size_t i) const
      {
        AssertIndexRange(i, n_nodes + n_particles);
        if (!is_node(i))
        {
          const std::size_t j = max_touches * (i - n_nodes);
          Touches           t;
          for (unsigned int c = 0; c < max_touches; ++c)
          {
            t.key[c]    = particle_key[j + c];
            t.offset[c] = particle_offset[j + c];
            t.gap[c]    = particle_gap[j + c];
            for (unsigned int d = 0; d < 3; ++d)
              t.normal[c][d] = particle_normal[3 * (j + c) + d];
          }
          return t;
        }
        if (in_place)
          return last_state_of_local(recorded[i]);
        return records[i].last;
      }
      /// Slave i's last state fetched into the cache ahead of its
      /// last_state() (an owned node's record: read in node order, behind
      /// the element kernel's sweep, it would miss).
      void
      prefetch_last_state(const std::size_t i) const
      {
        if (is_node(i) && in_place)
        {
          const char *const s
            = reinterpret_cast<const char *>(states + recorded[i]);
          __builtin_prefetch(s);
          __builtin_prefetch(s + sizeof(ContactState) - 1);
        }
      }
      /// Whether slave i may have ended the last step pressed into some
      /// segment: if not, no touch of its last_state() has a gap below 0
      /// (an owned node's compact stamp is read, not its state).
      bool
      may_have_pressed(const std::size_t i) const
      {
        return !is_node(i) || !in_place || pressed_at[recorded[i]] == step;
      }
      /// Of the owned node @p n: its touches, if the last step wrote them.
      Touches
      last_state_of_local(const unsigned int n) const
      {
        const ContactState &state = states[n];
        return state.step == step ? static_cast<const Touches &>(state)
                                  : Touches{};
      }
      /// The touches the last step left slave i with, read in place where
      /// they are one record (an owned node on one rank), else copied into
      /// @p scratch.
      const Touches &
      last_touches(const std::size_t i, Touches &scratch) const
      {
        if (is_node(i) && in_place)
        {
          const ContactState &state = states[recorded[i]];
          if (state.step == step)
            return state;
          scratch = Touches{};
          return scratch;
        }
        scratch = last_state(i);
        return scratch;
      }
    };

    /// No node in contact; @p solid's ranks and owned nodes.
    void
    initialize(const SolidModel &solid);

    /// This step's node slaves. @p full: every record refreshed (an
    /// all-gather), as a list build or patch needs; otherwise through the
    /// refresh lists where they hold.
    void
    gather_nodes(const SolidModel &solid, const bool full);
    /// No node slaves this step (their surface cannot touch).
    void
    clear_nodes();
    /// After a full gather and the lists' build: which slaves each rank
    /// needs from this one between builds, and where those it needs go.
    /// Slave i has candidates here if @p candidate_start[i] differs from
    /// @p candidate_start[i + 1].
    void
    find_refresh_lists(const MPI_Comm            communicator,
                       const unsigned int *const candidate_start);
    /// Whether the refresh lists hold (they are found after a full gather).
    bool
    refresh_lists_valid() const
    {
      return refresh_valid;
    }
    /// Whether every node record is current this step (a full gather, or
    /// one rank).
    bool
    all_current() const
    {
      return nodes_current;
    }

    /// A distributed cloud's particles as this step's slaves: a copy of
    /// every rank's, in rank order (position, velocity, mass, radius, contact
    /// state; force zero), which the returned cloud holds until the next
    /// call.
    ParticleCloud *
    gather_particles(const MPI_Comm communicator, const ParticleCloud &cloud);
    /// Whether this step's particles are the gathered copy.
    bool
    particles_gathered() const
    {
      return gathered;
    }
    /// The first of rank @p r's particles in the gathered copy.
    unsigned int
    particle_begin(const unsigned int r) const
    {
      return particle_start[r];
    }
    /// The gathered copy's forces and contact states to this rank's own
    /// particles in @p cloud.
    void
    scatter_particle_results(ParticleCloud &cloud) const;
    /// The particles of this step are this rank's own (not gathered).
    void
    use_own_particles()
    {
      gathered = false;
    }

    /// The node records, in rank order (current only where all_current()
    /// or for the slaves of the refresh lists).
    const UninitializedVector<NodeSlave> &
    nodes() const
    {
      return node_records;
    }
    std::size_t
    n_nodes() const
    {
      return node_records.size();
    }
    /// Where this step's slaves are read; @p cloud the step's particles
    /// (the gathered copy, if any), may be null.
    View
    view(const ParticleCloud *cloud) const;

    /// The owned nodes' contact states, which the contact law of this
    /// step writes (stamped with steps_ended() + 1).
    ContactState *
    states()
    {
      return node_state.data();
    }
    /// The owned nodes' stamps of View::pressed_at, which the contact law
    /// sets to steps_ended() + 1 where it writes a pressed touch.
    std::uint64_t *
    pressed_stamps()
    {
      return node_pressed_at.data();
    }
    /// Ends the step: the states written are the last step's now.
    void
    end_step()
    {
      ++steps;
    }

    /// The states into a checkpoint, and back.
    void
    save(CheckpointWriter &out) const;
    void
    load(CheckpointReader &in);

  private:
    unsigned int rank    = 0;
    unsigned int n_ranks = 1;

    UninitializedVector<NodeSlave> node_records; ///< in rank order
    /// On one rank: the records hold only who the slaves are (slave i is
    /// local node recorded_surface[i]); their positions, velocities and
    /// masses are read from these arrays of the solid.
    bool                       in_place      = false;
    const double              *step_position = nullptr;
    const double              *step_velocity = nullptr;
    const double              *step_mass     = nullptr;
    std::vector<unsigned int>  recorded_surface;
    std::vector<std::uint64_t> recorded_global; ///< of recorded_surface
    /// Under MPI: the surface nodes of each rank at the last full gather
    /// and where each rank's begin in the records; the own slaves (indices
    /// into solid.surface_nodes) sent to each rank between builds, and the
    /// slots refreshed from each rank; whether those lists hold, and
    /// whether every slot is current this step.
    std::vector<unsigned int>              gathered_counts, node_begin;
    std::vector<std::vector<unsigned int>> refresh_for, requested_from;
    bool                                   refresh_valid = false;
    bool                                   nodes_current = true;
    /// Kept buffers: this rank's slaves for the all-gather, the records
    /// sent to each rank between builds.
    std::vector<NodeSlave>              own_slaves;
    std::vector<std::vector<NodeSlave>> send_slaves;

    /// The gathered copy of a distributed cloud; rank r's particles from
    /// particle_start[r] on; whether this step's particles are it.
    std::shared_ptr<ParticleCloud> gathered_particles;
    std::vector<unsigned int>      particle_start;
    bool                           gathered = false;

    /// One per owned node.
    UninitializedVector<ContactState>  node_state;
    UninitializedVector<std::uint64_t> node_pressed_at; ///< View::pressed_at
    /// The contact steps ended (since the start or the restart).
    std::uint64_t steps = 0;
  };
} // namespace hyfrac

#endif
