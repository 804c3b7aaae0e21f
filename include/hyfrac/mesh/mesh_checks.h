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
} // namespace hyfrac

#endif
