#ifndef hyfrac_surface_tetrahedral_splitting_h
#define hyfrac_surface_tetrahedral_splitting_h

#include <array>
#include <cstdint>
#include <vector>

namespace hyfrac
{
  struct Snapshot;

  /**
   * The reference tetrahedral mesh of a run with its face neighbours, built
   * once from a snapshot (the mesh does not change during a run).
   */
  struct TetMesh
  {
    static constexpr unsigned int none = ~0u;

    std::vector<std::array<unsigned int, 4>> cells;
    /// The cell across the face opposite vertex k, or none.
    std::vector<std::array<unsigned int, 4>> neighbours;
    /// Edges numbered once: the nodes of each (lower first), and the edges
    /// of each cell in the order of local_edge().
    std::vector<std::array<unsigned int, 2>> edge_nodes;
    std::vector<std::array<unsigned int, 6>> cell_edges;
    /// Faces numbered once: the face of each cell opposite vertex k.
    std::vector<std::array<unsigned int, 4>> cell_faces;
    std::size_t                              n_faces = 0;
    std::size_t                              n_nodes = 0;

    /// The position in cell_edges of the edge between local vertices
    /// @p i != @p j.
    static unsigned int
    local_edge(const unsigned int i, const unsigned int j)
    {
      static constexpr unsigned int table[4][4]
        = {{6, 0, 1, 2}, {0, 6, 3, 4}, {1, 3, 6, 5}, {2, 4, 5, 6}};
      return table[i][j];
    }

    explicit TetMesh(const Snapshot &snapshot);

    /// Whether @p snapshot has this mesh (sizes and connectivity).
    bool
    matches(const Snapshot &snapshot) const;
  };

  /**
   * Where the splitting surface crosses each edge of a voided tetrahedron,
   * as the parameter t in [0, 1] from the edge's lower-numbered node, fixed
   * the first time a cell with that edge is seen failed and never changed
   * (the paper: computed once, stored in barycentric coordinates), so that
   * a fragment keeps its shape from frame to frame. Face points are the
   * mean of their three edge points and the centre the mean of the four
   * face points, so that t = 1/2 everywhere gives the mid-edge, mid-face and
   * mid-tetrahedron points of Nielson and Franck.
   *
   * midpoint: t = 1/2. damage: with vertex damages phi_a, phi_b on either
   * side of the threshold phi*, the point where the linear interpolant
   * crosses it, t = (phi* - phi_a) / (phi_b - phi_a), so that the less
   * damaged vertex keeps the material up to the threshold; clamped to
   * [0.1, 0.9] to keep every piece of finite size; t = 1/2 otherwise.
   */
  class SplitPoints
  {
  public:
    enum class Mode
    {
      midpoint,
      damage
    };

    SplitPoints(const Mode mode = Mode::midpoint, const double threshold = 0.5);

    /// Fixes the split points of the edges of the cells that are failed in
    /// @p snapshot and were not in the snapshots seen before. Snapshots
    /// must come in time order.
    void
    record(const Snapshot &snapshot, const TetMesh &mesh);

    /// t on edge @p e (TetMesh numbering) from its lower node.
    double
    from_lower(const unsigned int e) const
    {
      return e < lower_to_higher.size() ? lower_to_higher[e] : 0.5;
    }

  private:
    Mode                      mode;
    double                    threshold;
    std::vector<std::uint8_t> seen_failed;
    std::vector<std::uint8_t> fixed;
    std::vector<double>       lower_to_higher;
  };

  /**
   * The split cases of Nielson and Franck by the classes of the four
   * vertices of a voided tetrahedron: whole (one class), 3-1, 2-2, 2-1-1
   * and 1-1-1-1. Every case is cut in the 1-1-1-1 configuration (the
   * paper's choice, for coherence); the case is reported per frame.
   */
  enum class SplitCase
  {
    whole,
    three_one,
    two_two,
    two_one_one,
    one_one_one_one
  };

  SplitCase
  classify(const std::array<unsigned int, 4> &classes);

  /**
   * The boundaries of the fragments of one frame, by dynamic tetrahedral
   * splitting (paper Section 4; doc/surface.md says every rule and where it
   * departs from the paper).
   *
   * Pieces: the intact mesh falls into pieces (cells joined through shared
   * vertices; a single intact body is one piece), and every particle is a
   * piece of its own (a birth that joined a particle belongs to that one).
   * Each voided cell is cut into four corner regions, one per vertex
   * (mid-edge, mid-face and centre points, the 1-1-1-1 configuration); the
   * region of a vertex belongs to the piece of its vertex (node rule), or
   * the whole cell to its particle (element rule). Each piece draws its
   * regions on a virtual tetrahedron of its own: a particle's is fixed to
   * it at birth (x_p + frame (X - X_p)), a mesh piece's follows a base
   * triangle of the boundary surface (equations 12-14). A point shared by
   * several cells (edge and face points) is placed by the first cell that
   * needs it and reused by the others, the paper's edge timestamps.
   *
   * The surface of a piece is every face between a region (or intact
   * cell) of that piece and anything else; faces are subdivided only where
   * an edge belongs to a voided cell, so the intact body keeps its own
   * triangles elsewhere. Every piece's surface is closed and oriented
   * outwards, and in the reference configuration the pieces tile the mesh.
   */
  struct FragmentSurfaces
  {
    struct Piece
    {
      enum class Kind : unsigned int
      {
        body,    ///< a connected piece of the intact mesh
        particle ///< a particle and the material around it
      };
      Kind         kind;
      unsigned int body;
      /// particle: its origin (node, or cell with the element rule); body
      /// piece: its lowest node.
      unsigned int origin;
      unsigned int first_triangle = 0;
      unsigned int n_triangles    = 0;
    };

    std::vector<double>                      points; ///< 3 per point, m
    std::vector<double>                      point_damage;
    std::vector<std::array<unsigned int, 3>> triangles; ///< grouped by piece
    std::vector<Piece>                       pieces;
    /// Voided cells by SplitCase.
    std::array<unsigned int, 5> split_cases{};

    /// The triangles of piece @p p.
    std::vector<std::array<unsigned int, 3>>
    piece_triangles(const unsigned int p) const
    {
      return {triangles.begin() + pieces[p].first_triangle,
              triangles.begin() + pieces[p].first_triangle
                + pieces[p].n_triangles};
    }
  };

  FragmentSurfaces
  split_tetrahedra(const Snapshot    &snapshot,
                   const TetMesh     &mesh,
                   const SplitPoints &split_points);
} // namespace hyfrac

#endif
