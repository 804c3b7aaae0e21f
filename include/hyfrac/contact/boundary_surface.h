#ifndef hyfrac_contact_boundary_surface_h
#define hyfrac_contact_boundary_surface_h

#include <array>
#include <cstdint>
#include <vector>

namespace hyfrac
{
  class CheckpointWriter;
  class CheckpointReader;
  class SolidModel;

  /**
   * The boundary surface of the intact mesh: the master segments of
   * contact. A segment is a face of an intact element with no intact
   * element across it (the body's boundary, or a failed neighbour), its
   * vertices ordered so that the normal points out of the element.
   *
   * It is kept current incrementally: when an element fails, its own
   * segments go and the faces of its intact neighbours that it covered come
   * in, at a cost proportional to the number of failures, never a rebuild;
   * the other segments keep their indices.
   * Each rank holds the segments of its own elements; a failure on another
   * rank reaches it through the failure records every rank sees. A node is
   * a surface node when a segment of any rank has it.
   */
  class BoundarySurface
  {
  public:
    struct Segment
    {
      std::array<unsigned int, 3> nodes; ///< local nodes, outward order
      unsigned int                element;
      unsigned int                face; ///< the vertex the face is opposite
      /// The nodes' indices among all ranks' nodes (to know a slave node's
      /// own segments).
      std::array<std::uint64_t, 3> global_nodes;
      /// Names the face on every rank: 4 global cell index + face.
      std::uint64_t key;
    };

    /// The faces of the bodies' boundaries (no element has failed yet).
    void
    build(const SolidModel &solid);

    /// Updates the segments after the cells @p newly_failed (global cell
    /// indices, on any rank) failed; @p solid's failure flags and
    /// global_cells must already say so. Called on every rank with the same
    /// list. Returns whether the set of surface nodes changed, and if so
    /// refreshes solid.surface_nodes.
    bool
    remove_cells(SolidModel                      &solid,
                 const std::vector<unsigned int> &newly_failed);

    /// Names no segment: the key of an empty slot.
    static constexpr std::uint64_t no_key = ~std::uint64_t(0);

    /// The segments, by slot: a slot whose segment has gone stays empty
    /// (element invalid, key no_key) until a new segment takes it, so that a
    /// segment keeps its index for life.
    const std::vector<Segment> &
    segments() const
    {
      return segment_list;
    }

    /// Whether slot @p s holds a segment.
    bool
    alive(const std::size_t s) const
    {
      return segment_list[s].key != no_key;
    }

    /// The number of segments (slots that hold one).
    std::size_t
    n_segments() const
    {
      return n_live;
    }

    /// The index in segments() of the segment named @p key, or
    /// numbers::invalid_unsigned_int if it is not one now.
    unsigned int
    index_of(const SolidModel &solid, const std::uint64_t key) const;

    /// Changes with every change of the segments (on any rank).
    unsigned int
    revision() const
    {
      return changes;
    }

    /// Whether some element has failed: the surface has opened inside a
    /// body, whose pieces may now touch each other.
    bool
    opened() const
    {
      return changes > 0;
    }

    /// The state a restart needs: written into a checkpoint, read back.
    void
    save(CheckpointWriter &out) const;
    void
    load(CheckpointReader &in);

  private:
    void
    add(const SolidModel  &solid,
        const unsigned int element,
        const unsigned int face);
    void
    remove(const unsigned int element, const unsigned int face);

    std::vector<Segment> segment_list;
    /// Index in segment_list of face k of local element e at 4 e + k, or
    /// invalid.
    std::vector<unsigned int> segment_of_face;
    std::vector<unsigned int> segments_at_node;
    std::vector<unsigned int> free_slots;
    std::size_t               n_live  = 0;
    unsigned int              changes = 0;
  };
} // namespace hyfrac

#endif
