#ifndef hyfrac_mesh_mesh_checks_h
#define hyfrac_mesh_mesh_checks_h

#include <hyfrac/mesh/body_mesh.h>
#include <string>

namespace hyfrac
{
  struct BodyParameters;

  /**
   * The checks of a body's placed mesh that reading it does not make: no
   * seam (boundary faces at the same place without the same nodes: parts
   * that would pass through each other) and one connected piece (separate
   * pieces of one body are separate bodies). Throws InputError
   * naming body, mesh and an example. Returns the mesh's summary.
   */
  MeshSummary
  check_body_mesh(const BodyParameters &body, const BodyMesh &mesh);

  /// The warnings a summary calls for, one line each, or none: coincident
  /// vertices that make no seam, an extent far from what a fracture scene
  /// can be (units?), a worst element far smaller than the typical one (it
  /// sets the step for all).
  std::vector<std::string>
  mesh_warnings(const BodyParameters &body, const MeshSummary &summary);

  /// Memory a run takes per tetrahedron, bytes: measured on an elastic box
  /// of 320,000 tetrahedra at set-up (2.3 kB), rounded down, so that only a
  /// mesh that cannot fit is refused.
  constexpr double bytes_per_tetrahedron = 2000;

  /// Why @p n_tetrahedra cannot fit into this machine's memory
  /// (bytes_per_tetrahedron each): "N tetrahedra need about X GB, more
  /// than this machine's Y GB"; empty if they can.
  std::string
  memory_shortfall(const double n_tetrahedra);
} // namespace hyfrac

#endif
