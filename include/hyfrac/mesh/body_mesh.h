#ifndef hyfrac_mesh_body_mesh_h
#define hyfrac_mesh_body_mesh_h

#include <array>
#include <cstdint>
#include <deal.II/base/point.h>
#include <string>
#include <vector>

namespace hyfrac
{
  struct BodyParameters;

  /**
   * The tetrahedral mesh of one body in its placed initial configuration:
   * vertices, cells (four vertex indices in deal.II's order, positive
   * volume) and, per vertex, the set of boundary ids of the faces it lies on.
   */
  struct BodyMesh
  {
    std::vector<dealii::Point<3>>            vertices;
    std::vector<std::array<unsigned int, 4>> cells;
    std::vector<std::uint64_t>               vertex_boundary_ids;
    /// Vertices on any boundary face, whatever its id.
    std::vector<bool> vertex_on_boundary;
  };

  /**
   * Builds the mesh of @p body: generated (box, cylinder, sphere) or read
   * from a gmsh .msh file, or meshed from a .geo file by gmsh into
   * @p scratch_directory. Applies scale, rotation and translation, and
   * rejects inverted or degenerate tetrahedra naming body and element.
   */
  BodyMesh
  make_body_mesh(const BodyParameters &body,
                 const std::string    &scratch_directory);

  /// Signed volume of the tetrahedron (a, b, c, d) in deal.II's vertex order.
  double
  signed_volume(const dealii::Point<3> &a,
                const dealii::Point<3> &b,
                const dealii::Point<3> &c,
                const dealii::Point<3> &d);
} // namespace hyfrac

#endif
