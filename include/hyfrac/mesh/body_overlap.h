#ifndef hyfrac_mesh_body_overlap_h
#define hyfrac_mesh_body_overlap_h

#include <deal.II/base/numbers.h>
#include <deal.II/base/point.h>
#include <hyfrac/mesh/body_mesh.h>
#include <vector>

namespace hyfrac
{
  /// The deepest place where one body's placed mesh starts inside another's.
  struct BodyOverlap
  {
    /// Distance of the node from the other body's boundary, m; 0 if no
    /// boundary node of any body lies inside another body.
    double depth = 0;
    /// The body whose boundary node is inside, and the body it is inside.
    unsigned int     inner = dealii::numbers::invalid_unsigned_int;
    unsigned int     outer = dealii::numbers::invalid_unsigned_int;
    dealii::Point<3> node;
  };

  /**
   * The boundary nodes of each body that lie strictly inside a tetrahedron
   * of another body, and of those the one farthest from that body's
   * boundary surface (the exact distance to its nearest boundary face).
   * Bodies that touch (a node on the other's face, or behind it by rounding)
   * have depth 0 or nearly. Pairs of bodies whose bounding boxes are apart
   * by more than @p margin cost nothing more; the nodes of the others are
   * found through a grid, so the cost grows with the nodes in the shared
   * region and the elements over it.
   *
   * Every rank has every placed mesh, so this gives the same on every rank
   * without communication. A body can also pierce another between its
   * nodes (an edge through a face, with every node outside): that is not
   * seen, as contact would not see it either.
   */
  BodyOverlap
  deepest_body_overlap(const std::vector<BodyMesh> &meshes,
                       const double                 margin);
} // namespace hyfrac

#endif
