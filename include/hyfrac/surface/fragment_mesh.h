#ifndef hyfrac_surface_fragment_mesh_h
#define hyfrac_surface_fragment_mesh_h

#include <hyfrac/surface/tetrahedral_splitting.h>

namespace hyfrac
{
  /// What is done to the surfaces after the splitting.
  struct SurfaceProcessing
  {
    /// Edges shorter than this are collapsed (CGAL edge collapse, sharp
    /// edges kept), m; 0: no simplification.
    double simplification_length = 0;
    /// Dihedral angle above which an edge is a sharp feature, degrees.
    double feature_angle = 60;
    /// Iterations of angle smoothing with the sharp edges held; 0: none.
    unsigned int smoothing_iterations = 0;
  };

  /// CGAL's verdict on one piece's surface.
  struct PieceCheck
  {
    bool   manifold = false; ///< every edge in two faces, one fan per vertex
    bool   closed   = false; ///< every edge met in both directions equally
    bool   outward  = false; ///< oriented outwards (positive volume)
    double volume   = 0;     ///< enclosed, m^3 (signed)
    unsigned int triangles = 0;
  };

  struct ProcessedSurfaces
  {
    FragmentSurfaces        surfaces; ///< after simplification and smoothing
    std::vector<PieceCheck> checks;   ///< of each piece, after processing
    std::size_t             triangles_before = 0;
    std::size_t             triangles_after  = 0;
  };

  /**
   * Builds a CGAL Surface_mesh for every piece, checks it (manifold,
   * closed, outward), and simplifies and smooths it as asked. A piece that
   * touches itself along an edge or at a vertex only is no 2-manifold (the
   * element rule's intact mesh can be such, never the node rule's): it is
   * passed through unprocessed, its closure and volume checked on the
   * triangles themselves.
   */
  ProcessedSurfaces
  process_fragments(const FragmentSurfaces  &surfaces,
                    const SurfaceProcessing &processing);
} // namespace hyfrac

#endif
