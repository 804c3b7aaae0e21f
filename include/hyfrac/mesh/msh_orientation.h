#ifndef hyfrac_mesh_msh_orientation_h
#define hyfrac_mesh_msh_orientation_h

#include <string>

namespace hyfrac
{
  /**
   * Reads the nodes and tetrahedra of an ASCII gmsh file (format 2.x or 4.1)
   * as written, and throws an InputError naming body, file and element
   * (gmsh tag and index among the tetrahedra) if one is inverted.
   *
   * deal.II's GridIn silently re-orients inverted cells, which hides a
   * broken mesh; hyfrac rejects it instead. Files this reader does not
   * understand are left to GridIn, which reports its own errors.
   */
  void
  check_msh_orientation(const std::string &file_name,
                        const std::string &body_name);
} // namespace hyfrac

#endif
