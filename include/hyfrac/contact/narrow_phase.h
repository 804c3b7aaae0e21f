#ifndef hyfrac_contact_narrow_phase_h
#define hyfrac_contact_narrow_phase_h

#include <cstdint>
#include <functional>
#include <hyfrac/base/uninitialized_vector.h>
#include <hyfrac/contact/candidate_lists.h>
#include <hyfrac/contact/contact_slaves.h>
#include <mpi.h>
#include <vector>

namespace hyfrac
{
  class BoundarySurface;
  class SolidModel;

  /**
   * The narrow phase of SurfaceContact: each step, the segments some slave
   * lists (the listed segments) get their plane and dual vectors at the
   * current positions, and every slave is tested against its candidates.
   *
   * A slave is in contact with a segment (a hit) when it lies behind the
   * segment's plane by less than the segment's size R and its projection
   * falls inside the triangle, or beside it by at most a quarter of the
   * depth (the gaps between the prisms of a bent surface); of several, the
   * one whose closest point is nearest (ties: the smaller key). The hit
   * carries what the contact law needs: the weights of the contact point,
   * the plane's normal, the reduced mass of the slave and the contact point,
   * the point's velocity, the segment element's rate and the depth the
   * penalty ignores (a slave already behind the plane at the last step
   * without being in contact keeps that depth out of the penalty).
   *
   * Candidates are tested four at a time in vector lanes (base/lanes.h)
   * against frames stored in the order the slaves first list them, so that
   * the slaves, which are in mesh order along a space-filling curve, read
   * the frames nearly in sequence. The hits are found by fixed chunks of
   * slaves (base/parallel_chunks.h): the same on any number of threads.
   */
  class NarrowPhase
  {
  public:
    /// @p this_rank: the rank the hits it makes are on.
    void
    initialize(const unsigned int this_rank)
    {
      rank = this_rank;
    }

    /// A slave behind one of this rank's segments.
    struct Hit
    {
      /// For a record whose every field is set next (find_hits): not
      /// zeroed first.
      static constexpr struct Unset
      {
      } unset{};
      Hit() = default;
      explicit Hit(Unset)
      {
      }

      unsigned int slave;
      unsigned int nodes[3]; ///< the segment's, on its rank
      unsigned int rank;
      /// The segment's place in the listed frames (in what was padding).
      unsigned int listed;
      /// The depth the penalty ignores (<= 0), from the slave's last step.
      double        offset;
      std::uint64_t key;
      double        gap;       ///< < 0
      double        distance2; ///< to the closest point, squared
      double        weights[3];
      double        normal[3];
      double        point_velocity[3];
      /// Of the slave and the contact point, whose mass is
      /// 1 / sum_a (w_a^2 / m_a).
      double reduced_mass;
      double element_rate; ///< 1 / the segment element's step, 1/s
    };

    /// The listed segments' planes and dual vectors at the current
    /// positions, every step before find_hits().
    void
    update_frames(const SolidModel &solid);
    /// The listed segments (listed_slots, candidate_frame) and their keys,
    /// nodes, element rates (@p element_rate per local element) and
    /// reaches, from the candidate lists @p lists: after every build or
    /// patch of the lists.
    void
    index(const BoundarySurface     &surface,
          const CandidateLists      &lists,
          const std::vector<double> &element_rate);
    /// Whether the listed segments were indexed for @p lists (after a
    /// restart they are not).
    bool
    indexed_for(const CandidateLists &lists) const
    {
      return frame_start.size() == lists.start().size();
    }
    /// The listed segments forgotten (after a restart).
    void
    clear();
    /// What is done with the hits of chunk k of the slaves (k times the
    /// chunk size on), on the thread that found them.
    using ChunkHits
      = std::function<void(std::size_t, const std::vector<Hit> &)>;
    /// This rank's hits this step, one per slave in contact, in slave
    /// order, by chunks of slaves (hit_parts); each chunk's to @p found
    /// (may be null) as soon as they are found.
    /// @p slaves: where the slaves are read; @p previous_step brought them
    /// where they are.
    void
    find_hits(const SolidModel          &solid,
              const ContactSlaves::View &slaves,
              const double               previous_step,
              const ChunkHits           *found);
    /// Every rank's hits gathered, and per slave the nearest one (ties: the
    /// smaller key) into hits(): the same choice on every rank.
    void
    nearest_hits_of_all_ranks(const MPI_Comm communicator);
    /// After nearest_hits_of_all_ranks(): the hits of every rank, in slave
    /// order, one per slave.
    const std::vector<Hit> &
    hits() const
    {
      return merged_hits;
    }

    /// This rank's hits by chunks of slaves, in slave order.
    const std::vector<std::vector<Hit>> &
    hit_parts() const
    {
      return parts;
    }

  private:
    /// A listed segment in one cache line: its plane this step, as the
    /// unit normal n and level n . a (so that a slave p is n . p - level
    /// in front: the first test reads four doubles, not seven; both zero
    /// for an empty slot); then what is set when it is listed and read
    /// only for a block of candidates with a lane behind the plane: its
    /// depth limit, its key (which decides between equally near segments)
    /// and its nodes, which a hit reads next (in the same line: a record
    /// of their own would be cold at every step, behind the element
    /// kernel's sweep).
    struct alignas(64) ListedPlane
    {
      double        normal[3];
      double        level;
      double        reach;
      std::uint64_t key;
      unsigned int  nodes[3];
    };
    /// The dual vectors of a listed segment this step, which give the
    /// barycentric weights of its vertices b and c, with their levels:
    /// w_b = b . p - b . a, w_c likewise; read only for
    /// the slaves behind its plane, four doubles at a time.
    struct alignas(64) ListedDual
    {
      double b[3];
      double b_level;
      double c[3];
      double c_level;
    };

    /// A slave's nearest candidate so far: its distance squared, its key
    /// (the smaller one between equally near candidates), its depth, the
    /// weights of its vertices and its place in the listed planes.
    struct Nearest
    {
      double        distance2;
      std::uint64_t key;
      double        gap;
      double        weights[3];
      unsigned int  at;
    };
    /// For a slave at @p p behind some of its candidates
    /// candidate_frame[@p first, @p last) but over none of their triangles:
    /// the nearest of those it is beside by at most a quarter of its depth,
    /// by the closest point of their edges (positions @p x), into @p best.
    /// For a slave at @p p: the nearest of its candidates
    /// frames[@p first, @p last) that it is behind and over (within 1e-6 of
    /// an altitude; ties: the smaller key) into @p best, its weights not yet
    /// normalised; whether there is one. @p any_behind: whether it is behind
    /// any of their planes at all.
    static bool
    nearest_over(const double *const       p,
                 const unsigned int        first,
                 const unsigned int        last,
                 const ListedPlane *const  planes,
                 const ListedDual *const   duals,
                 const unsigned int *const frames,
                 Nearest                  &best,
                 bool                     &any_behind);
    /// A chunk's hits completed: the contact points' masses and velocities
    /// (nodal @p v and @p m), the segments' element rates, and the depth
    /// the penalty ignores, from where the slaves were against the planes
    /// at the previous step.
    static void
    complete_hits(std::vector<Hit>          &hits,
                  const ContactSlaves::View &slaves,
                  const double *const        v,
                  const double *const        m,
                  const double *const        rates,
                  const double               previous_step);
    void
    nearest_beside(const double      *x,
                   const double      *p,
                   const unsigned int first,
                   const unsigned int last,
                   Nearest           &best) const;

    unsigned int rank = 0;
    /// The slots some slave lists, in the order the slaves (which are in
    /// mesh order, along a space-filling curve) first list them, so that
    /// the narrow phase reads their frames nearly in sequence; for each
    /// candidate, its slot's place there (slave i's from frame_start[i], in
    /// whole fours filled up with the sentinel: the last listed plane,
    /// behind which no slave is); and the listed frames.
    UninitializedVector<unsigned int> listed_slots, frame_start,
      candidate_frame;
    UninitializedVector<ListedPlane> listed_planes;
    UninitializedVector<ListedDual>  listed_duals;
    /// The listed segments' element rates (1 / the element's stable step).
    UninitializedVector<double> listed_rate;
    /// The listed segments' nodes four at a time, as update_frames()
    /// gathers them (lane l of block k: listed segment 4 k + l). An empty
    /// slot, the sentinel and the lanes past it read node 0 three times: a
    /// degenerate triangle, whose zero normal and level no slave is behind,
    /// as the empty plane's.
    struct ListedBlock
    {
      unsigned int node[3][4];
      unsigned int highest = 0; ///< of node
    };
    UninitializedVector<ListedBlock> listed_blocks;

    std::vector<std::vector<Hit>> parts;
    /// Under MPI: this rank's hits joined, every rank's gathered, and the
    /// nearest per slave of those.
    std::vector<Hit> own_hits, gathered_hits, merged_hits;
  };
} // namespace hyfrac

#endif
